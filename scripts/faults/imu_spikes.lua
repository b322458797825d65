scenario{ name = "imu-spikes", duration = 12, seed = 7, perception = "oracle" }
drone{ position = {0, 0, -1.5} }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "hover" }
imu{ spike_rate = 5, spike_gyro = 25, spike_accel = 150 }
expect{ commands_bounded = true, max_filter_resets = 0, min_imu_rejected = 1 }
expect{ position_error = {below = 0.07, after = 4} }
