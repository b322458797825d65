-- exit: 2
-- output: after the end of any run
-- line: 4
every(1e300, function() end)
