-- exit: 2
-- output: a metatable with __gc is not available
-- line: 5
-- Lua runs finalizers with hooks off: a looping one could never be stopped.
setmetatable({}, {__gc = function() while true do end end})
