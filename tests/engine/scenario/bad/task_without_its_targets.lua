-- error: controller{ task = "hover" } needs two or more targets (target i to hold, and target j for the direction), but targets{} at task_without_its_targets.lua:3 declares 1; add targets, or choose task = "hover-one" (one target)
-- line: 4
targets{ {position = {2.5, 0, -1.5}} }
controller{ task = "hover" }
expect{ no_collision = true }
