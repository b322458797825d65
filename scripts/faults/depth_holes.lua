scenario{ name = "depth-holes", duration = 12, seed = 7 }
drone{ position = {0, 0, -1.5} }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "hover" }
at(5.0, function() depth_holes{ duration = 3, fraction = 0.6, size = 32, name = "holes" } end)
expect{ commands_bounded = true, max_filter_resets = 0 }
expect{ position_error = {below = 0.07, after = 5} }
expect{ recovered = {position_error = 0.07, within = 2, after_event = "holes"} }
