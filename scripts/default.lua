-- The built-in default (what `rvs run` flies without a file): the paper's avoidance experiment,
-- episode 1 (Sec. IV-F). The drone hovers in front of two target balls 2.5 m ahead; a tennis ball
-- is thrown at it from the front at 7.4 m/s and it must dodge without touching it or the ground.
-- engine/sim/scenario_spec.hpp keeps the same values as ScenarioSpec's defaults.
-- Measured (camera, 60 Hz): evaluation seeds 1000-1099: 100 of 100 pass (Wilson 95 % 96.3-100 %),
-- closest approach median 0.539 m, 5th percentile 0.191 m; the lowest a dodge goes is 0.32 m above
-- the ground (median 0.57 m) (README, "Where rvs stands")
-- (`tools/rvs sweep scripts/default.lua --repeat --runs 100 --base-seed 1000 -j 2`). The history
-- of the controller on these seeds is in the README: 95 of 100 (five dives to 0.18-0.29 m) before
-- the dodge's floor counted the braking distance; 100 of 100 with a median of 0.953 m at 40 Hz
-- before the dodge's climb start, damped rate steps and floor; 20 of 20 on seeds 1000-1019 with a
-- median of 0.264 m before the hover iMPC flew the approach to the goal, the miss was predicted on
-- the ball's arc and the thrust bound was raised to 22 m/s².

scenario{ name = "avoid-backward", duration = 8, seed = 7 }   -- camera perception (the default)

drone{ position = {0, 0, -1.5}, yaw_deg = 0 }                       -- NED: z = -1.5 is 1.5 m up
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }   -- balls on a bracket

-- The paper's avoidance weights and limits (d = 2 m, Q_obs = 600) with rvs's horizon N = 20 and
-- the LQR terminal cost: with N = 4 the full simulation tumbles the drone (see flight_computer.hpp).
controller{ task = "avoid", horizon = 20, iterations = 3, safe_distance = 2.0, obstacle_weight = 600 }
hover{ offset = {-0.5, 0, 0} }                                      -- p_h = p0 - 0.5 e1

at(3.0, function()
  throw{ from = {5, 0, -1.6}, at = "drone", speed = 7.4, name = "ball" }
end)

expect{ would_hit = "ball" }   -- a real threat: a drone that stayed put would be hit
expect{ no_collision = true }
expect{ min_altitude = 0.3 }          -- a dodge that ends on the ground is not a dodge
