-- A session of `rvs view` on scripts/default.lua: the operator's 6 actions at the 1 ms ticks where they took effect,
-- with explicit velocities and world forces, then the original scenario unchanged. They come first
-- because they fired first within their tick; `rvs run` on this file replays the session.
at(0.800, function() push{ force = {-0.7771535164497181, 2.8975907944134964, 0}, frame = "world", duration = 0.1, name = "operator push" } end)
at(0.900, function() push{ force = {-1.1530286686975852, 2.7695712464497957, 0}, frame = "world", duration = 0.1, name = "operator push" } end)
at(3.000, function() throw{ from = {-2.2689512934470253, 1.3654674580515624, -2.4663466387572845}, velocity = {6.3265987181735746, -2.97353979501065, 0.3636065823008283}, name = "operator throw" } end)
at(5.000, function() push{ force = {2.995033098346892, 0.17255938052339692, 0}, frame = "world", duration = 0.1, name = "operator push" } end)
at(5.100, function() push{ force = {2.9994174438845693, -0.05911850235719282, 0}, frame = "world", duration = 0.1, name = "operator push" } end)
at(5.200, function() push{ force = {2.999800872685636, -0.034564783154190135, 0}, frame = "world", duration = 0.1, name = "operator push" } end)
-- ---- scripts/default.lua ----
-- The built-in default (what `rvs run` flies without a file): the paper's avoidance experiment,
-- episode 1 (Sec. IV-F). The drone hovers in front of two target balls 2.5 m ahead; a tennis ball
-- is thrown at it from the front at 7.4 m/s and it must dodge without touching it or the ground.
-- engine/sim/scenario_spec.hpp keeps the same values as ScenarioSpec's defaults.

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

expect{ no_collision = true }
expect{ min_altitude = 0.3 }          -- a dodge that ends on the ground is not a dodge
