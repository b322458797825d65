-- exit: 2
-- output: rate_hz = 1e+09 Hz: must be from 0.01 to 100 Hz
-- line: 4
camera{ rate_hz = 1e9 }
