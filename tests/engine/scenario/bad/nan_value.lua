-- error: scenario{}: duration is
-- line: 4
local nan = 0 / 0
scenario{ name = "nan", duration = nan }
