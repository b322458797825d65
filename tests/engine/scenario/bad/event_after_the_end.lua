-- error: at(20, …) is after the end of the run (duration 5 s)
-- line: 4
scenario{ name = "late", duration = 5 }
at(20, function() end)
