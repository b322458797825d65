-- error: 'dofile' is not available in scenarios
-- line: 3
dofile("/etc/passwd")
