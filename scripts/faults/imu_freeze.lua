scenario{ name = "imu-freeze", duration = 14, seed = 7, perception = "oracle" }
drone{ position = {0, 0, -1.5} }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "hover" }
at(5.0, function() imu_freeze{ duration = 2.0, name = "frozen" } end)
at(5.5, function() push{ force = {0, 2, 0}, duration = 0.5, name = "shove" } end)
expect{ commands_bounded = true, min_imu_rejected = 1 }
expect{ recovered = {position_error = 0.07, within = 5, after_event = "frozen"} }
