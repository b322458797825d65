-- exit: 2
-- output: out of range; every number in a scenario is within
-- line: 4
airframe{ motor_max_thrust = 1e300 }
