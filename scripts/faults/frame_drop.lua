-- Camera frame drops (issue 9) on the dodge: a fifth of the frames never arrive (seeded, their
-- own stream) while the paper's 7.4 m/s ball comes in. The filter predicts through the gaps on the
-- IMU; the obstacle is seen on fewer frames.
-- Measured (oracle, seed 7): 94 of 480 frames dropped, 13 measurements gated, 0.26 s of IMU-only
-- prediction (the dodge also turns the targets out of view); no contact (closest 0.41 m), no
-- re-initialisation; the commands reach their bounds (7, 7, 5 rad/s, 22 m/s²) and stay inside.
scenario{ name = "frame-drop-dodge", duration = 8, seed = 7, perception = "oracle" }
drone{ position = {0, 0, -1.5} }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "avoid" }
camera{ frame_drop = 0.2 }
at(3.0, function() throw{ from = {5, 0, -1.6}, at = "drone", speed = 7.4, name = "ball" } end)
expect{ commands_bounded = true, max_filter_resets = 0, no_collision = true, min_altitude = 0.3 }
