-- exit: 2
-- output: the draw's name must be text
-- line: 4
local x = random.uniform(1, 2, "\200")
