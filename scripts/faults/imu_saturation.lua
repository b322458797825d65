-- IMU saturation (issue 9): the gyro runs at its smallest full scale, ±250 °/s (4.36 rad/s), and a
-- 6 rad/s yaw stab at 5 s drives it into the stops. The flight computer sees readings at the
-- range, counts them and keeps them with 30x noise (the clipped value has the right sign and is
-- the nearest there is to the truth; the last good sample, from before the stab, would say the
-- drone is not turning at all).
-- Measured (oracle, seed 7): 67 samples clipped, 68 rejected onboard as saturated; no
-- re-initialisation; back under 0.15 m 3.29 s and under 0.1 rad 2.87 s after the stab. The same
-- stab with the ±2000 °/s range: 3.18 s and 2.73 s, so saturation costs 0.11 s and 0.14 s.
-- (Before the iMPC weighed the heading as the heading — TaskWeights in src/control/impc.hpp — the
-- position came back in 2.23 s but the heading took 8.35 s; this script's bounds were 3 s and 9 s
-- then.)
-- Replacing the clipped readings by the last good sample (the first design) lost the targets:
-- 8.8 s of IMU-only prediction and never recovered.
scenario{ name = "imu-saturation", duration = 14, seed = 7, perception = "oracle" }
drone{ position = {0, 0, -1.5} }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "hover" }
imu{ gyro_range = 4.363323 }
at(5.0, function() spin{ rate = {0, 0, 6}, name = "stab" } end)
expect{ commands_bounded = true, max_filter_resets = 0, min_imu_rejected = 40 }
expect{ recovered = {position_error = 0.15, within = 3.5, after_event = "stab"} }
expect{ recovered = {orientation_error = 0.1, within = 3.5, after_event = "stab"} }
