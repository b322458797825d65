-- error: imu{}: spike_rate is set but spike_gyro and spike_accel are 0: give a spike size
-- line: 4
scenario{ name = "spikes", duration = 2 }
imu{ spike_rate = 5 }
