-- @title: Hover with two targets (model (2))
-- @paper: Sec. IV-E, Fig. 9 bounds with the second target of Figs. 11-12: with two targets the
--   heading is observable, so the drone holds position and heading without drift.
-- @figure: error < 0.07 m after 2.5 s; no drift (issue 6: world position within 0.07 m)
-- @bounds: position error < 0.07 m and direction error < 0.05 rad from t = 2.5 s (0.33 s stricter
--   than the paper, see hover_one_target.lua). "No drift: the world position stays within 0.07 m"
--   is measured by rvs report from the telemetry (after t = 2.5 s).
-- @measured: (camera, seed 7) error under 0.07 m 1.72 s after the goal; from t = 2.5 s the error
--   stays <= 0.033 m and the direction error <= 0.024 rad, speed <= 0.04 m/s. The world position
--   moves 0.079 m from where it was at 2.8 s: y goes -0.04 -> -0.01 m while the drone settles (3-6
--   s), then creeps 0.04 m with 1 deg of yaw over 14 s.
-- @differs: the issue's "world position within 0.07 m" (not a DSL expectation; rvs report measures
--   it) is missed at 0.079 m, mostly the tail of the convergence plus a steady 0.025 m position
--   error. Within the paper's own bounds (0.07 m, and 0.05 rad = 0.1 m sideways at the targets' 2
--   m) it holds.

scenario{ name = "hover-two-targets", duration = 20, seed = 7 }
drone{ position = {0, 0, -1.5}, yaw_deg = 0 }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "hover" }
hover{ offset = {-0.5, 0, 0} }

expect{ no_collision = true, min_altitude = 0.3 }
expect{ position_error = {below = 0.07, after = 2.5} }
expect{ orientation_error = {below = 0.05, after = 2.5} }
