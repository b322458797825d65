-- @title: Sudden rotation
-- @paper: Sec. IV-E, Figs. 13-14. A landing gear is stabbed: the position error goes up to 1.35 m
--   (on the body y axis) and the direction error up to 0.7 rad; the drone is back under 0.15 m and
--   0.05 rad after 6.1 s.
-- @figure: peak 1.35 m (body y) / 0.7 rad; recovered (0.15 m, 0.05 rad) after 6.1 s
-- @setup: an instantaneous yaw-rate impulse of 3.8 rad/s (spin{rate}) at t = 5 s: the heading
--   swings ~0.7 rad, and with the target 2 m ahead that moves p by ~1.3 m along body y.
-- @bounds: recovered (0.15 m, 0.05 rad) within 6.1 s of the impulse.
-- @measured: (camera, seed 7) peak position error 1.35 m (|dp| y 1.17 m, x 0.61 m) and direction
--   error 0.67 rad; recovered (0.15 m, 0.05 rad) 1.47 s after the impulse (position alone 0.91 s).
-- @differs: rvs recovers 4x faster than the paper (1.47 s vs 6.1 s). The impulse is a clean
--   body-rate step with the airframe otherwise at rest; the stab in Fig. 13 also shoved the drone
--   sideways and the real rate loop had to catch a tumbling airframe. With oracle perception, yaw
--   3.0 / 3.8 / 5.0 rad/s gave peaks of 0.86 / 1.34 / 2.18 m and recoveries of 0.73 / 1.17 / 6.83
--   s; adding 1 rad/s of roll to 3.8 gives 1.41 m / 0.70 rad, recovered in 1.51 s.
-- @paper-preset: the hover iMPC's P_N = Q returns as slowly as in the hover experiments (on the
--   model alone the 0.5 m hover displacement decays with a 9 s time constant): 1 of 10 recovers
--   within 6.1 s (median 8.3 s). With the LQR terminal as the only change 10 of 10 pass. No plant,
--   sensor or estimator parameter changes it (README, "The paper's controller as published";
--   oracle, seeds 1000-1009: `tools/rvs sweep scripts/paper/sudden_rotation.lua --repeat --runs 10
--   --base- seed 1000 -j 2 --perception oracle --set controller.preset=paper`).

scenario{ name = "sudden-rotation", duration = 16, seed = 7 }
drone{ position = {0, 0, -1.5}, yaw_deg = 0 }
camera{ rate_hz = 40 }  -- the paper's detection rate (rvs's default is 60)
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "hover" }
hover{ offset = {-0.5, 0, 0} }

at(5.0, function()
  spin{ rate = {0, 0, 3.8}, name = "stab" }
end)

expect{ no_collision = true, min_altitude = 0.3 }
expect{ recovered = {position_error = 0.15, orientation_error = 0.05, within = 6.1, after_event = "stab"} }
