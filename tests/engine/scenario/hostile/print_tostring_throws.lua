-- exit: 2
-- output: __tostring raised
-- line: 4
print(setmetatable({}, {__tostring = function() error("__tostring raised") end}))
