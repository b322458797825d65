-- @title: Avoidance, episode 1 (backward)
-- @paper: Sec. IV-F, Figs. 17-18. A ball thrown from the front is detected at 2.5 m, comes within
--   the safe distance d = 2 m 0.2 s later and the drone starts to react; the relative speed is up
--   to 7.4 m/s. The drone pitches up and moves backward, up to 1.3 m from the hover position, and
--   is back within 0.3 m of it 4.8 s after it started to react.
-- @figure: seen at 2.5 m, reacts at 2 m, 7.4 m/s relative; moves back up to 1.3 m; under 0.3 m 4.8
--   s after reacting
-- @setup: scripts/default.lua's throw: a tennis ball from (5, 0, -1.6) aimed at the drone at 7.4
--   m/s, at t = 4 s (the drone hovers at x = 0.5 m, ~4.5 m from the launch point).
-- @bounds: no collision, altitude >= 0.3 m, recovered (position error < 0.3 m) within 4.8 s of the
--   throw. The throw comes ~0.3 s before the ball is within 2 m, so measured from the throw this is
--   stricter than the paper's "4.8 s from reacting".
-- @measured: (camera, seed 7) the ball is seen at 4.33 m (the camera sees 6 m; the paper detected
--   it at 2.5 m) and is within d 0.41 s after the throw; it passes 0.199 m from the drone, which has
--   climbed 0.46 m by then; at most 0.97 m from its hover point, back under 0.3 m 2.05 s after the
--   throw (1.64 s after reacting; bound 4.8 s). The dodge (summary.json throws[].dodge) is 0.97 m,
--   mostly up: body +0.42 forward, -0.37 right, -0.79 down m within 1.5 s - a climb, not the
--   paper's 1.3 m backward. The throw would hit a drone that stayed put (undisturbed miss
--   -0.001 m). The seed-7 figures were measured before the 30 ms actuation-delay default; with the
--   dodge's climb start, damped rate steps and floor the drone dodges 0.99 m down, the ball passes
--   0.666 m from its hull, the lowest point is 0.61 m and it is back under 0.3 m 1.75 s after the throw.
--   Evaluation seeds 1000-1009: 10 of 10 pass (Wilson 95 % 72-100 %), closest approach median
--   0.274 m (9 of 10 before it) (`tools/rvs sweep scripts/paper/avoid_backward.lua --repeat
--   --runs 10 --base-seed 1000 -j 2`).
-- @differs: until the hover iMPC took over once the ball recedes (FlightComputerSettings::recovery)
--   this episode failed: the avoidance iMPC also flew the return, and with N = 20, the LQR terminal
--   and the avoidance weights (v: 30, 5, 5; rates +-7 rad/s, thrust down to 2 m/s^2) a 1-2 m error
--   after the dodge became bang-bang rate commands; the targets left the image and the drone flew
--   off blind (seed 7: 34.7 m, hit the ground; it failed on every tuning seed). The paper's N = 4 with P_N = Q
--   is myopic enough to return gently; rvs needs the longer horizon for the dodge itself.
-- rvs's avoidance controller as shipped (rvs_avoid_settings() in src/flight_computer/
-- flight_computer.hpp): the paper's weights, limits, d = 2 m and Q_obs = 600, N_iter = 3, with a
-- longer horizon and the LQR terminal cost (the paper's N = 4 tumbles the full simulation); while no
-- ball approaches, the hover iMPC flies (controller{ recovery = "hover" }, the default).
-- @paper-preset: P_N = Q over the 80 ms horizon: the avoidance iMPC dodges but has no cost-to-go to
--   fly back with, and the drone falls to the ground (0 of 10; on the model alone it tumbles, 134 m
--   from the hover point 6 s after the throw: `rvs model-sim avoid --preset paper`). No plant,
--   camera or estimator parameter changes it (scripts/sweeps/paper_plant.lua: 0 of 800). With the
--   LQR terminal 1 of 10 pass, with it and N = 20 5, with it and the 30 ms command-lag prediction
--   0: the N = 4 iMPC's high gain against a real rate loop and motors (its hover alone stays up on
--   6 of 10 seeds). Oracle, seeds 1000-1009 (README, "The paper's controller as published").

scenario{ name = "avoid-backward", duration = 12, seed = 7 }
drone{ position = {0, 0, -1.5}, yaw_deg = 0 }
camera{ rate_hz = 40 }  -- the paper's detection rate (rvs's default is 60)
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
-- rvs's avoidance controller as shipped (rvs_avoid_settings() in src/flight_computer/
-- flight_computer.hpp): the paper's weights, limits, d = 2 m and Q_obs = 600, N_iter = 3, with a
-- longer horizon and the LQR terminal cost (the paper's N = 4 tumbles the full simulation).
controller{ task = "avoid", safe_distance = 2.0, obstacle_weight = 600 }
hover{ offset = {-0.5, 0, 0} }

at(4.0, function()
  throw{ from = {5, 0, -1.6}, at = "drone", speed = 7.4, name = "ball" }
end)

expect{ would_hit = "ball" }   -- a real threat: a drone that stayed put would be hit
expect{ no_collision = true, min_altitude = 0.3 }
expect{ recovered = {position_error = 0.3, within = 4.8, after_event = "ball"} }
