-- exit: 2
-- output: name must be text
-- line: 5
scenario{ duration = 0.2 }
at(0.1, function() push{ force = {1, 0, 0}, duration = 0.05, name = "\xff\xfe" } end)
