-- error: attempt to load a binary chunk
-- line: 4
local f, err = load("\27Lua\84\0\25\147\13\10\26\10")
if not f then error(err) end
