-- exit: 2
-- output: pixels in flight
-- line: 4
camera{ width = 4096, height = 4096, rate_hz = 1000, latency = 1 }
