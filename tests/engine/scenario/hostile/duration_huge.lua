-- exit: 2
-- output: duration = 1e+09 s: must be at most 3600 s
-- line: 4
scenario{ duration = 1e9 }
