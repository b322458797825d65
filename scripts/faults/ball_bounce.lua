scenario{ name = "ball-bounce", duration = 10, seed = 7, perception = "oracle" }
drone{ position = {0, 0, -1.5} }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "hover" }
at(3.0, function() throw{ from = {5, 0, -1.6}, at = "drone", speed = 7.4, name = "hit" } end)
expect{ commands_bounded = true, min_collisions = 1, min_altitude = 0.3 }
expect{ recovered = {position_error = 0.15, within = 5, after_event = "hit"} }
