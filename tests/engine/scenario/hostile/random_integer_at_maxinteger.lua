-- exit: 2
-- output: random integers are drawn within
-- line: 4
local n = random.integer(math.maxinteger - 1, math.maxinteger)
