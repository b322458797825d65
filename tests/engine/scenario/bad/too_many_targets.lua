-- error: targets{}: 5 targets given; 1 to 4 are supported
-- line: 3
targets{ {position = {2, 0, -1}}, {position = {2, 1, -1}}, {position = {2, 2, -1}}, {position = {2, 3, -1}}, {position = {2, 4, -1}} }
