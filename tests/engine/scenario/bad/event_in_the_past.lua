-- error: at(-1, …) is in the past
-- line: 3
at(-1, function() end)
