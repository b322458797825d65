-- exit: 2
-- output: unknown key 'a(b'
-- line: 4
scenario{ ["a(b"] = 1 }
