-- exit: 2
-- output: each coordinate must be within
-- line: 4
drone{ position = {0, 0, -1e7} }
