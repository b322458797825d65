-- exit: 2
-- output: width = 8192: must be a whole number from 16 to 1280
-- line: 4
camera{ width = 8192, height = 8192 }
