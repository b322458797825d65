-- exit: 2
-- output: table.move: moving the elements 1 to
-- line: 4
table.move({}, 1, 1e12, 1)
