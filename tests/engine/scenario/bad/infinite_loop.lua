-- error: instruction budget exceeded
-- line: 4
local n = 0
while true do n = n + 1 end
