-- exit: 2
-- output: telemetry_rate_hz = 1e+09 Hz: must be from 0.01 to 1000 Hz
-- line: 4
scenario{ telemetry_rate_hz = 1e9 }
