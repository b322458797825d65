-- error: drone{}: position must be a list of 3 numbers
-- line: 3
drone{ position = "up there" }
