-- error: math.randomseed is not available
-- line: 3
math.randomseed(42)
