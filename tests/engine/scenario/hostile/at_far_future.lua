-- exit: 2
-- output: after the end of any run
-- line: 4
at(1e300, function() end)
