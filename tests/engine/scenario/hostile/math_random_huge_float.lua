-- exit: 2
-- output: random integers are drawn within
-- line: 4
local n = math.random(1, 1e300)
