-- exit: 2
-- output: telemetry_rate_hz = 4e-07 Hz: must be from 0.01 to 1000 Hz
-- line: 4
scenario{ telemetry_rate_hz = 4e-7 }
