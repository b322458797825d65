-- exit: 2
-- output: cannot be turned into text
-- line: 5
-- An error object whose __tostring raises: turned into text under protection.
error(setmetatable({}, {__tostring = function() error("x") end}))
