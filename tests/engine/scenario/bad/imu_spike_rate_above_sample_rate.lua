-- error: spike_rate = 1000 spikes/s exceeds the sample rate 400 Hz: at most one spike per sample
-- line: 5
scenario{ name = "spikes", duration = 2 }
imu{ rate_hz = 400,
     spike_rate = 1000, spike_gyro = 10 }
