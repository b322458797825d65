-- error: 'require' is not available in scenarios
-- line: 3
local socket = require("socket")
