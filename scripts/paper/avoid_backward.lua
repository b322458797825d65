-- @title: Avoidance, episode 1 (backward)
-- @paper: Sec. IV-F, Figs. 17-18. A ball thrown from the front is detected at 2.5 m, comes within
--   the safe distance d = 2 m 0.2 s later and the drone starts to react; the relative speed is up
--   to 7.4 m/s. The drone pitches up and moves backward, up to 1.3 m from the hover position, and
--   is back within 0.3 m of it 4.8 s after it started to react.
-- @figure: seen at 2.5 m, reacts at 2 m, 7.4 m/s relative; moves back up to 1.3 m; under 0.3 m 4.8
--   s after reacting
-- @setup: scripts/default.lua's throw: a tennis ball from (5, 0, -1.6) aimed at the drone at 7.4
--   m/s, at t = 4 s (the drone hovers at x = 0.5 m, ~4.5 m from the launch point).
-- @bounds: no collision, altitude >= 0.3 m, recovered (position error < 0.3 m) within 4.8 s of the
--   throw. The throw comes ~0.3 s before the ball is within 2 m, so measured from the throw this is
--   stricter than the paper's "4.8 s from reacting".
-- @measured: (camera, seed 7, commit 6af8890: rvs_avoid_settings() with N = 20, the paper's R and
--   Q_g = 640, and the gyro-aided target tracker) the ball is seen at 4.33 m (the camera sees 6 m;
--   the paper detected it at 2.5 m) and is within d 0.41 s after the throw; it passes 0.199 m from
--   the drone, which has risen 0.46 m by then (x +0.08, y -0.14 m): the dodge is now a climb, not
--   the paper's 1.3 m backward. The climb does not stop: 4.7 m up by t = 7 s, the targets leave the
--   camera's 58 deg vertical view, the drone flies off blind and hits the ground 25 m away (lowest
--   0.03 m): never back under 0.3 m (bound 4.8 s). Seeds 1-6: 0 of 6 pass (2 hit the ground, 4
--   never come back; final errors 2.3-18.7 m).
-- @differs: History of this episode while the avoidance was being reworked (same script): with N =
--   15 and 2 R, seed 7 dodged (0.136 m) and then crashed because the tracker labelled a re-acquired
--   target as the obstacle (fixed by the gyro-aided tracker, 0eca632: 7 such rows left here, from
--   47-54); with N = 20 and R it passed (0.037 m, back 3.53 s after the throw, 4 of 6 seeds), the
--   iMPC tilting 30-70 deg within 0.2 s with the rates at their bounds (with oracle perception 3 of
--   6 seeds crashed; avoid_sideward.lua with 5 ms instead of 30 ms motors still rolled 76 deg in
--   0.2 s: the tilt is planned, not lag). With the tilt weight raised (Q_g = 640) the dodge became
--   a climb that runs the targets out of view. What the iMPC lacks for all three: nothing in its
--   cost keeps the targets inside the camera's 87 x 58 deg view.
-- @known-failing: the dodge climbs 4.7 m, loses the targets and the drone crashes (altitude 0.03 m,
--   bound 0.3 m; never back under 0.3 m, bound 4.8 s); seeds 1-6 pass 0 of 6

scenario{ name = "avoid-backward", duration = 12, seed = 7 }
drone{ position = {0, 0, -1.5}, yaw_deg = 0 }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
-- rvs's avoidance controller as shipped (rvs_avoid_settings() in src/flight_computer/
-- flight_computer.hpp): the paper's weights, limits, d = 2 m and Q_obs = 600, N_iter = 3, with a
-- longer horizon and the LQR terminal cost (the paper's N = 4 tumbles the full simulation).
controller{ task = "avoid", safe_distance = 2.0, obstacle_weight = 600 }
hover{ offset = {-0.5, 0, 0} }

at(4.0, function()
  throw{ from = {5, 0, -1.6}, at = "drone", speed = 7.4, name = "ball" }
end)

expect{ no_collision = true, min_altitude = 0.3 }
expect{ recovered = {position_error = 0.3, within = 4.8, after_event = "ball"} }
