-- error: targets{} entry 2: radius = -0.1 m: must be positive
-- line: 3
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}, radius = -0.1} }
