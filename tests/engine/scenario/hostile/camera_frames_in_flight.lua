-- exit: 2
-- output: pixels in flight
-- line: 4
camera{ width = 1280, height = 800, rate_hz = 100, latency = 1 }
