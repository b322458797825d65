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
-- @measured: (camera, seed 7, rvs_avoid_settings() with N = 20 and the paper's R) the ball is seen
--   at 4.31 m (the camera sees 6 m; the paper detected it at 2.5 m) and is within d 0.45 s after
--   the throw; it passes 0.037 m from the drone, which has pitched up and moved (x -0.29, y -0.11,
--   z +0.03) m by then, backward as in the paper; at most 0.80 m from the hover point (mostly
--   sideways, y -0.77 m; the paper: 1.3 m backward); back under 0.3 m 3.53 s after the throw, 3.08
--   s after reacting (the paper: 4.8 s). Seeds 1-6: 4 of 6 pass (camera); seed 4 touches the ball
--   and crashes, seed 5 does not get back under 0.3 m.
-- @differs: Two causes make rvs's dodges fragile (a sweep flips them: `rvs_report.py --sweep 1-6`).
--   (1) Perception: a dodge tilts the drone 30-70 deg within 0.1-0.2 s and the targets leave the
--   image; when they come back, the tracker (src/perception/target_tracker) labels a target it
--   cannot re-identify as "a further ball", i.e. the obstacle, and the iMPC dodges its own target,
--   2 m away, inside d. Every crashing camera run of the sweep shows the obstacle estimate sitting
--   on a target while the real ball is metres away (here, seed 7: 47 of 198 tracked rows, from t =
--   5.05 s; this run survives it). It needs no ball: the avoid task hovering with a spin{rate = {0,
--   0, 6}} at 4 s (the targets out of view for 1 s) tracks an "obstacle" for 1.34 s from t = 4.09
--   s. (2) Control: the avoidance iMPC commands bang-bang rates (omega_x, omega_y at +-7 rad/s,
--   omega_z at +-5 rad/s) and plans tilts of 70-80 deg within 0.2 s; nothing in its cost keeps the
--   targets inside the camera's 87 x 58 deg view, so they are lost and the hover part has nothing
--   to come back to: with oracle perception (true identities) the same script crashes in seeds 1, 2
--   and 3, and avoid_sideward.lua in all of seeds 1-6. Motor lag is not the driver: with a 5 ms
--   instead of 30 ms motor time constant avoid_sideward.lua (oracle) still rolls to 76 deg in 0.2 s
--   and fails seeds 1-6. The controller is being retuned (rvs_avoid_settings(): N = 20 and the
--   paper's R at the time of these runs; with the N = 15, 2 R committed before, seed 7 crashed
--   through cause 1 at t ~ 5.1 s and the throws at 3.0 s and 3.5 s passed).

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
