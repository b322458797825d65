-- exit: 2
-- output: string.gsub: matching this pattern
-- line: 6
-- The same through the string metatable (s:gsub).
local s = string.rep("ab", 5000)
local r = s:gsub("(a*)*b", "")
