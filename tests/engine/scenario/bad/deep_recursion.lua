-- error: stack overflow
-- line: 3
local function deeper(n) return 1 + deeper(n + 1) end
deeper(1)
