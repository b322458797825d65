-- error: '}' expected (to close '{' at line 4)
-- line: 5
scenario{ name = "syntax", duration = 2 }
drone{ position = {0, 0, -1.5 }
targets{ {position = {2.5, 0, -1.5}} }
