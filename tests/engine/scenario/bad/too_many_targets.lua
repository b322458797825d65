-- error: targets{}: 3 targets given; 1 or 2 are supported
-- line: 3
targets{ {position = {2, 0, -1}}, {position = {2, 1, -1}}, {position = {2, 2, -1}} }
