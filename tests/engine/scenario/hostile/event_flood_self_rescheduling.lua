-- exit: 2
-- output: too many events scheduled
scenario{ duration = 2 }
local function f()
  at(sim.time() + 0.001, f)
  at(sim.time() + 0.001, f)
end
at(0, f)
