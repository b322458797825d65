-- error: drone{}: unknown key 'postion' (did you mean 'position'?)
-- line: 4
scenario{ name = "typo", duration = 2 }
drone{ postion = {0, 0, -1.5} }
