-- @title: Avoidance, episode 2 (forward)
-- @paper: Sec. IV-F and supplementary Sec. VI.2: the drone moves forward to avoid the ball and is
--   back at the hover position within 3.93 s. (The geometry of the throw is only in the video; the
--   main text gives none.)
-- @figure: moves forward; no collision; back at the hover position within 3.93 s
-- @setup: a lob from the front right and above: launched 2.5 m ahead, 0.8 m to the right and 0.8 m
--   above the hovering drone (inside the camera's 87 deg x 58 deg field of view), aimed at 7.4 m/s
--   at a point 0.7 m behind the drone at its height. It comes down over and behind the drone, so
--   the way out is forward and down, under it.
-- @bounds: no collision, altitude >= 0.3 m, recovered (position error < 0.3 m, as in episode 1)
--   within 3.93 s of the throw.
-- @measured: (camera, seed 7) seen at 2.54 m, within d 0.11 s after the throw; the ball passes
--   0.115 m from the drone, which has barely moved by then (x -0.05, y -0.11, z -0.07 m); it then
--   moves forward and down under it, up to 1.26 m (x +1.02, y -0.52, z +0.52 m) from its hover
--   point, and is back under 0.3 m 2.81 s after the throw (2.70 s after reacting).
-- @differs: the throw's geometry is a guess (the paper has it only in its video). The dodge before
--   the pass is small: 0.3 s between the ball entering d = 2 m and passing is not enough for the
--   drone (30 ms motors, a real rate loop) to move far; the clearance comes mostly from the aim.
--   The first geometry tried (from 2.5 m ahead, 1.5 m right, 0.1 m up, aimed 0.45 m behind) passes
--   too, but the drone goes mostly down and sideways (x +0.22 m); launched 0.2 m lower (0.1 m below
--   the drone) the drone tumbles through the mislabelled-target fault of avoid_backward.lua.

scenario{ name = "avoid-forward", duration = 12, seed = 7 }
drone{ position = {0, 0, -1.5}, yaw_deg = 0 }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "avoid", horizon = 15, iterations = 3, safe_distance = 2.0, obstacle_weight = 600 }
hover{ offset = {-0.5, 0, 0} }

at(4.0, function()
  local p = drone.position()
  throw{ from = {p[1] + 2.5, p[2] + 0.8, p[3] - 0.8}, at = {p[1] - 0.7, p[2], p[3]}, speed = 7.4, name = "ball" }
end)

expect{ no_collision = true, min_altitude = 0.3 }
expect{ recovered = {position_error = 0.3, within = 3.93, after_event = "ball"} }
