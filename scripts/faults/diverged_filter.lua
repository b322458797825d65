-- A diverged filter (issue 9): the IMU driver freezes at 5 s for 1.5 s and 0.1 s later a 3.8 rad/s
-- yaw stab turns the drone. Bridged on the commands, the filter never sees the stab: its estimate
-- turns with the commands while the drone has turned away, and when both targets are in view
-- again every frame is gated out. After 20 gated frames in a row (0.33 s) the flight computer
-- declares the filter diverged, re-initialises it from the next frame, waits the goal delay
-- (0.3 s, on zero rates and hover thrust: the gyro is still frozen, so the level hold does not
-- know which way is down) and flies on to the same goal.
-- Measured (oracle, seed 7): one re-initialisation, at 6.13 s (consecutive gate rejections), flying
-- on the new filter 0.05 s later; before it the true error had grown to 1.31 m (0.6 s with only
-- target j in view, which the filter cannot use alone); back under 0.15 m and 0.05 rad 1.48 s
-- after the freeze began.
scenario{ name = "diverged-filter", duration = 14, seed = 7, perception = "oracle" }
drone{ position = {0, 0, -1.5} }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "hover" }
at(5.0, function() imu_freeze{ duration = 1.5, name = "frozen" } end)
at(5.1, function() spin{ rate = {0, 0, 3.8}, name = "stab" } end)
expect{ commands_bounded = true, min_filter_resets = 1, max_filter_resets = 1 }
expect{ max_estimate_error = {below = 0.1, after = 8} }
expect{ recovered = {position_error = 0.15, orientation_error = 0.05, within = 5, after_event = "frozen"} }
