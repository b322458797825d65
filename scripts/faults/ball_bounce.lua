-- A ball that bounces off the drone (issue 9): the hover controller does not dodge, and the paper's
-- 7.4 m/s throw from the front hits it (Bullet contact on the mesh's convex parts; restitution of a
-- tennis ball). The hit kicks the body rate in one physics step: the onboard IMU check holds that
-- sample back as a possible spike and accepts the new level on the next. The filter must follow
-- the kick from the camera (no divergence, no re-initialisation) and the drone fly back.
-- Measured (oracle, seed 7): 1 contact at 3.71 s; 2 IMU samples held back; no re-initialisation;
-- the estimate within 0.033 m of the truth after the first second; back under 0.15 m 0.92 s after
-- the throw.
scenario{ name = "ball-bounce", duration = 10, seed = 7, perception = "oracle" }
drone{ position = {0, 0, -1.5} }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "hover" }
at(3.0, function() throw{ from = {5, 0, -1.6}, at = "drone", speed = 7.4, name = "hit" } end)
expect{ commands_bounded = true, min_collisions = 1, min_altitude = 0.3, max_filter_resets = 0 }
expect{ max_estimate_error = {below = 0.1, after = 1} }
expect{ recovered = {position_error = 0.15, within = 3, after_event = "hit"} }
