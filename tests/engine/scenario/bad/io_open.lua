-- error: 'io' is not available in scenarios
-- line: 3
local f = io.open("/etc/passwd")
