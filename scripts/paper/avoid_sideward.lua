-- @title: Avoidance, episode 3 (sideward)
-- @paper: Sec. IV-F and supplementary Sec. VI.2: the drone moves sideways to avoid the ball and is
--   back at the hover position within 2.68 s. (The geometry of the throw is only in the video.)
-- @figure: moves sideways; no collision; back at the hover position within 2.68 s
-- @setup: the ball comes from straight ahead (3 m, between the two targets) but aimed 0.35 m to the
--   right of the drone at 7.4 m/s: the obstacle cost's gradient points left, so the drone dodges
--   sideways.
-- @bounds: no collision, altitude >= 0.3 m, recovered (position error < 0.3 m, as in episode 1)
--   within 2.68 s of the throw.
-- @measured: (camera, seed 7) seen at 2.79 m, within d 0.15 s after the throw; closest 0.411 m, the
--   drone having moved (x -0.22, y -0.23) m by then; it goes up to 1.24 m (y -1.19 m) to the left
--   and is back under 0.3 m 1.60 s after the throw (1.45 s after reacting).
-- @differs: faster back than the paper's 2.68 s; the throw's geometry is a guess (the paper has it
--   only in its video).

scenario{ name = "avoid-sideward", duration = 12, seed = 7 }
drone{ position = {0, 0, -1.5}, yaw_deg = 0 }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "avoid", horizon = 15, iterations = 3, safe_distance = 2.0, obstacle_weight = 600 }
hover{ offset = {-0.5, 0, 0} }

at(4.0, function()
  local p = drone.position()
  throw{ from = {p[1] + 3.0, p[2], p[3] - 0.1}, at = {p[1], p[2] + 0.35, p[3]}, speed = 7.4, name = "ball" }
end)

expect{ no_collision = true, min_altitude = 0.3 }
expect{ recovered = {position_error = 0.3, within = 2.68, after_event = "ball"} }
