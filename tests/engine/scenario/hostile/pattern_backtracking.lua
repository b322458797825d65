-- exit: 2
-- output: string.find: matching this pattern
-- line: 5
-- Pattern matching runs in C, out of reach of the instruction budget: its work is capped.
local found = string.find(string.rep("a", 3000), ".-.-.-.-.-.-.-.-b")
