-- exit: 2
-- output: load: the reader function gave more than
-- line: 6
-- A reader that feeds an endless comment: the parser would follow it for ever.
local first = true
local f = load(function()
  if first then first = false return "--[[" end
  return string.rep("x", 4096)
end)
