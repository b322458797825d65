-- @title: Avoidance, episode 3 (sideward)
-- @paper: Sec. IV-F and supplementary Sec. VI.2: the drone moves sideways to avoid the ball and is
--   back at the hover position within 2.68 s. (The geometry of the throw is only in the video.)
-- @figure: moves sideways; no collision; back at the hover position within 2.68 s
-- @setup: the ball comes from straight ahead (3 m, between the two targets) but aimed 0.35 m to the
--   right of the drone at 7.4 m/s: the obstacle cost's gradient points left, so the drone dodges
--   sideways.
-- @bounds: no collision, altitude >= 0.3 m, recovered (position error < 0.3 m, as in episode 1)
--   within 2.68 s of the throw.
-- @measured: (camera, seed 7, commit 6af8890: rvs_avoid_settings() with N = 20, the paper's R and
--   Q_g = 640, and the gyro-aided target tracker) seen at 2.79 m, within d 0.15 s after the throw;
--   closest 0.406 m, the drone having moved (x -0.21, y -0.23) m by then; it goes up to 1.45 m (y
--   -1.28, z -0.66 m) to the left and up and is back to 0.074 m at t = 8 s, but then drifts away
--   again while its estimate stays at the goal: at 12 s the true error is 0.44 m and the estimated
--   target position is 0.47 m from the true one (targets seen all along). Never back under 0.3 m
--   for good (bound 2.68 s). Seeds 1-6: 0 of 6 pass (one recovers in 4.1 s, the others never).
-- @differs: The throw's geometry is a guess (the paper has it only in its video). The drift after
--   the dodge is new with the gyro-aided tracker and the Q_g = 640 avoidance (with N = 20, R and
--   the old tracker seed 7 passed, back 1.93 s after the throw, 1 of 6 seeds): the filter settles
--   on measurements that are not target i's true position, worth a look in the tracker's
--   re-identification (0eca632) and the filter's biases after a violent dodge.
-- @known-failing: after the dodge the estimate of target i parts from the truth (0.47 m at 12 s)
--   and the drone drifts off: never back under 0.3 m (bound 2.68 s); seeds 1-6 pass 0 of 6. With
--   the divergence monitor (issue 9, branch robustness) the gated frames after the dodge declare
--   the filter diverged at 6.38 s; re-initialised, it is back under 0.3 m 5.01 s after the throw
--   (bound 2.68 s: still failing; the other seeds not re-measured).

scenario{ name = "avoid-sideward", duration = 12, seed = 7 }
drone{ position = {0, 0, -1.5}, yaw_deg = 0 }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
-- rvs's avoidance controller as shipped (rvs_avoid_settings() in src/flight_computer/
-- flight_computer.hpp): the paper's weights, limits, d = 2 m and Q_obs = 600, N_iter = 3, with a
-- longer horizon and the LQR terminal cost (the paper's N = 4 tumbles the full simulation).
controller{ task = "avoid", safe_distance = 2.0, obstacle_weight = 600 }
hover{ offset = {-0.5, 0, 0} }

at(4.0, function()
  local p = drone.position()
  throw{ from = {p[1] + 3.0, p[2], p[3] - 0.1}, at = {p[1], p[2] + 0.35, p[3]}, speed = 7.4, name = "ball" }
end)

expect{ no_collision = true, min_altitude = 0.3 }
expect{ recovered = {position_error = 0.3, within = 2.68, after_event = "ball"} }
