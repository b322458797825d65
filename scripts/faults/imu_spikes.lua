-- IMU spikes (issue 9): the driver delivers single corrupted samples, 5 per second on average, each
-- with 25 rad/s added to the rate and 150 m/s² to the specific force in random directions (a
-- flaky SPI line, a brown-out). The flight computer must catch each one (a jump from the last good
-- sample that the next sample does not confirm), replace it with the last good sample and fly on.
-- Measured (oracle, seed 7): 53 spikes injected, 53 rejected onboard, none let through; no filter
-- re-initialisation; the hover error after 4 s is 0.047 m, about as without spikes (0.046 m); after
-- the first second the estimate is never further than 0.0080 m from the truth (0.0081 m without).
scenario{ name = "imu-spikes", duration = 12, seed = 7, perception = "oracle" }
drone{ position = {0, 0, -1.5} }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "hover" }
imu{ spike_rate = 5, spike_gyro = 25, spike_accel = 150 }
expect{ commands_bounded = true, max_filter_resets = 0, min_imu_rejected = 40 }
expect{ position_error = {below = 0.07, after = 4} }
expect{ max_estimate_error = {below = 0.05, after = 1} }
