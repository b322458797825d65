-- @title: Avoidance, episode 2 (forward)
-- @paper: Sec. IV-F and supplementary Sec. VI.2: the drone moves forward to avoid the ball and is
--   back at the hover position within 3.93 s. (The geometry of the throw is only in the video; the
--   main text gives none.)
-- @figure: moves forward; no collision; back at the hover position within 3.93 s
-- @setup: a lob from the front right and above: launched 2.5 m ahead, 0.5 m to the right and 1.0 m
--   above the hovering drone (inside the camera's 87 deg x 58 deg field of view), aimed at 7.4 m/s
--   at a point 0.12 m behind the drone's centre at its height. It comes down onto the rear of the
--   drone: a drone that stays put is hit (undisturbed miss -0.003 m, expect{ would_hit }), and the
--   way out is forward and down, under it.
-- @bounds: the throw would hit; no collision, altitude >= 0.3 m, recovered (position error < 0.3 m,
--   as in episode 1) within 3.93 s of the throw.
-- @measured: (camera, seed 7) the drone climbs 0.86 m (body: mostly up) and the ball passes
--   0.070 m from its hull; back under 0.3 m 1.75 s after the throw, never below 1.49 m. Evaluation
--   seeds 1000-1009: 10 of 10 pass (Wilson 95 % 72-100 %) (`tools/rvs report -j 2 --sweep
--   1000-1009`). Before the dodge's climb start, damped rate steps and floor (README, "Why the
--   defaults are what they are") it moved forward and down, not far enough, and passed 1 of 10;
--   the climb start is what takes it over the lob instead of under it.
-- @differs: The throw's geometry is a guess (the paper has it only in its video). The previous aim
--   (0.7 m behind the drone) missed a drone that stayed put by 0.207 m, so its no-collision verdict
--   could not fail. Against a lob that would hit, the dodge starts too late: 0.3 s between the ball
--   entering d = 2 m and reaching the drone is not enough to move the ~0.2 m it needs.
-- rvs's avoidance controller as shipped (rvs_avoid_settings() in src/flight_computer/
-- flight_computer.hpp): the paper's weights, limits, d = 2 m and Q_obs = 600, N_iter = 3, with a
-- longer horizon and the LQR terminal cost (the paper's N = 4 tumbles the full simulation); while no
-- ball approaches, the hover iMPC flies (controller{ recovery = "hover" }, the default).
-- @paper-preset: P_N = Q over the 80 ms horizon: the avoidance iMPC dodges but has no cost-to-go to
--   fly back with, and the drone falls to the ground (0 of 10; 2 also touched; on the model alone
--   it tumbles, 134 m from the hover point 6 s after the throw: `rvs model-sim avoid --preset
--   paper`). No plant, camera or estimator parameter changes it (scripts/sweeps/paper_plant.lua: 0
--   of 800). With the LQR terminal 0 (9 touched) of 10 pass, with it and N = 20 2, with it and the
--   30 ms command-lag prediction 0: the N = 4 iMPC's high gain against a real rate loop and motors
--   (its hover alone stays up on 6 of 10 seeds). Oracle, seeds 1000-1009 (README, "The paper's
--   controller as published").

scenario{ name = "avoid-forward", duration = 12, seed = 7 }
drone{ position = {0, 0, -1.5}, yaw_deg = 0 }
camera{ rate_hz = 40 }  -- the paper's detection rate (rvs's default is 60)
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
-- rvs's avoidance controller as shipped (rvs_avoid_settings() in src/flight_computer/
-- flight_computer.hpp): the paper's weights, limits, d = 2 m and Q_obs = 600, N_iter = 3, with a
-- longer horizon and the LQR terminal cost (the paper's N = 4 tumbles the full simulation).
controller{ task = "avoid", safe_distance = 2.0, obstacle_weight = 600 }
hover{ offset = {-0.5, 0, 0} }

at(4.0, function()
  local p = drone.position()
  throw{ from = {p[1] + 2.5, p[2] + 0.5, p[3] - 1.0}, at = {p[1] - 0.12, p[2], p[3]}, speed = 7.4, name = "ball" }
end)

expect{ would_hit = "ball" }
expect{ no_collision = true, min_altitude = 0.3 }
expect{ recovered = {position_error = 0.3, within = 3.93, after_event = "ball"} }
