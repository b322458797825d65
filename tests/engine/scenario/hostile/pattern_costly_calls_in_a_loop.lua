-- exit: 2
-- output: time limit exceeded
-- Each call is under the cap, but the loop would run for ever: the clock is checked before each.
local s = string.rep("a", 150)
while true do string.find(s, "a*a*b") end
