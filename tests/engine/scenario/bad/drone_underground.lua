-- error: drone{}: position z = 1.5 m is not above the ground
-- line: 3
drone{ position = {0, 0, 1.5} }
