-- A frozen IMU driver (issue 9): from 5 s the driver repeats its last sample for 2 s (the sensor's
-- data registers stopped updating; the timestamps still advance), and half a second in the drone
-- is shoved sideways with 2 N for 0.5 s, so the IMU misses a real manoeuvre. The flight computer
-- sees eight bit-identical samples, calls the driver frozen and propagates on the commands the
-- rate loop is tracking (with 30x IMU noise) until live samples return.
-- Measured (oracle, seed 7): 799 samples frozen, 793 rejected onboard (the first six repeats pass
-- before the run is long enough to tell), 785 of them bridged by the commands; 1.98 s in the
-- degraded-IMU mode; no re-initialisation; the estimate stays within 0.043 m of the truth; back
-- under the 0.07 m hover bound 0.75 s after the freeze ends.
scenario{ name = "imu-freeze", duration = 14, seed = 7, perception = "oracle" }
drone{ position = {0, 0, -1.5} }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "hover" }
at(5.0, function() imu_freeze{ duration = 2.0, name = "frozen" } end)
at(5.5, function() push{ force = {0, 2, 0}, duration = 0.5, name = "shove" } end)
expect{ commands_bounded = true, max_filter_resets = 0, min_imu_rejected = 700 }
expect{ max_estimate_error = {below = 0.1, after = 1} }
expect{ recovered = {position_error = 0.07, within = 2, after_event = "frozen"} }
