-- exit: 2
-- output: cannot be turned into text
-- line: 5
scenario{ duration = 0.2 }
at(0.1, function() error(setmetatable({}, {__tostring = function() while true do end end})) end)
