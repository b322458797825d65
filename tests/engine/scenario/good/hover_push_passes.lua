-- A short hover in front of two targets with a small lateral push; oracle perception keeps it fast.
-- Expectations loose enough to hold: no collision, the drone stays up, back near hover after the push.
scenario{ name = "hover-push", duration = 6, seed = 3, perception = "oracle" }
drone{ position = {0, 0, -1.5} }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "hover" }
hover{ offset = {-0.5, 0, 0} }

at(2.0, function()
  push{ force = {0, 1.0, 0}, frame = "world", duration = 0.5, name = "shove" }
end)

expect{ no_collision = true, min_altitude = 0.3 }
expect{ recovered = {position_error = 1.0, within = 3.0, after_event = "shove"} }
