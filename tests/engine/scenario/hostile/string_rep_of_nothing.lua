-- exit: 2
-- output: the empty repetition returned at once
-- line: 6
-- Lua would loop maxinteger times copying nothing.
local s = string.rep("", math.maxinteger)
error("the empty repetition returned at once" .. s)
