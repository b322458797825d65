-- error: string.dump is not available in scenarios
-- line: 3
local bytes = string.dump(function() return 1 end)
