-- Depth holes (issue 9), on rendered camera frames: for 3 s from 5 s the stereo depth loses 60 %
-- of the image in 32 px blocks, drawn afresh each frame (glare, texture-less patches). A ball
-- under a hole has no depth and is not measured; one half under a hole gives a biased depth that
-- the innovation gate catches.
-- Measured (camera, seed 7): 180 frames with holes; telemetry rows with both targets seen
-- (targets_seen) drop from all to 24 %, with none 17 %; 101 measurements gated; 0.16 s of IMU-only
-- prediction; no re-initialisation; the hover error stays <= 0.032 m through the holes (bound
-- 0.07 m).
scenario{ name = "depth-holes", duration = 12, seed = 7 }
drone{ position = {0, 0, -1.5} }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "hover" }
at(5.0, function() depth_holes{ duration = 3, fraction = 0.6, size = 32, name = "holes" } end)
expect{ commands_bounded = true, max_filter_resets = 0 }
expect{ position_error = {below = 0.07, after = 5} }
expect{ recovered = {position_error = 0.07, within = 2, after_event = "holes"} }
