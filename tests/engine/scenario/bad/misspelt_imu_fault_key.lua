-- error: imu{}: unknown key 'spike_gyr' (did you mean 'spike_gyro'?)
-- line: 4
scenario{ name = "typo", duration = 2 }
imu{ spike_rate = 1, spike_gyr = 20 }
