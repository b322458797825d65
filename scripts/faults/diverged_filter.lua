scenario{ name = "diverged-filter", duration = 14, seed = 7, perception = "oracle" }
drone{ position = {0, 0, -1.5} }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "hover" }
at(5.0, function() imu_freeze{ duration = 1.5, name = "frozen" } end)
at(5.1, function() spin{ rate = {0, 0, 3.8}, name = "stab" } end)
expect{ commands_bounded = true, min_filter_resets = 1 }
expect{ recovered = {position_error = 0.15, orientation_error = 0.05, within = 8, after_event = "frozen"} }
