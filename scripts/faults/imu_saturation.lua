scenario{ name = "imu-saturation", duration = 14, seed = 7, perception = "oracle" }
drone{ position = {0, 0, -1.5} }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "hover" }
imu{ gyro_range = 4.363323 }
at(5.0, function() spin{ rate = {0, 0, 6}, name = "stab" } end)
expect{ commands_bounded = true, min_imu_rejected = 1 }
expect{ recovered = {position_error = 0.15, within = 3, after_event = "stab"} }
expect{ recovered = {orientation_error = 0.1, within = 9, after_event = "stab"} }
