-- exit: 2
-- output: event calls in one simulated tick
-- line: 6
-- Each call schedules the next for the same tick: the chain would never let the tick end.
scenario{ duration = 1 }
local function f() at(sim.time(), f) end
at(0.01, f)
