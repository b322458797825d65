-- exit: 2
-- output: the globals' metatable is locked
-- line: 5
-- Replacing the strict globals' metatable would make every unknown name a silent no-op.
setmetatable(_ENV, {__index = function() return function() end end})
no_such_function()
