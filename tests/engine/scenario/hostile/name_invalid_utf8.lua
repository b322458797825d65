-- exit: 2
-- output: name must be text: valid UTF-8 with no NUL byte
-- line: 4
scenario{ name = "\255" }
