-- exit: 2
-- output: unknown name 'no_such_function'
-- line: 5
local mt = getmetatable(_ENV)  -- the lock's text, not the metatable
no_such_function(mt)
