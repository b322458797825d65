-- exit: 2
-- output: a metatable with __gc is not available
-- line: 6
scenario{ duration = 0.2 }
at(0.1, function()
  setmetatable({}, {__gc = function() while true do end end})
end)
