-- error: memory cap of 64 MiB exceeded
-- line: 3
local s = string.rep("x", 1 << 28)   -- 256 MiB
