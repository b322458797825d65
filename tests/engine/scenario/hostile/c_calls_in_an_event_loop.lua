-- exit: 2
-- output: 1 s of Lua in the events of one simulated tick
-- line: 9
-- One instruction can be a long C call (tonumber on a long string, an insert at the front of a
-- long list): the clock is checked before every call, so the loop ends soon after the deadline.
scenario{ duration = 0.2 }
at(0.01, function()
  local s, t = string.rep("1", 1e7), {}
  while true do tonumber(s, 2) table.insert(t, 1, 0) end
end)
