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
-- @measured: (camera, seed 7) the ball is seen at 4.29 m (the camera sees 6 m; the paper detected
--   at 2.5 m), within d 0.44 s after the throw; it passes 0.136 m from the drone without contact,
--   the drone having moved (x -0.19, y +0.10, z +0.46 down) m. Then the drone tumbles and hits the
--   ground (lowest 0.03 m, 10.8 m away): never back under 0.3 m.
-- @differs: the tumble is a perception fault, not the dodge. After the pass the targets leave the
--   image while the drone tilts hard; when they come back the tracker (src/perception/
--   target_tracker) labels a target that it cannot re-identify as "a further ball", i.e. the
--   obstacle: from t ~ 5.1 s the obstacle estimate sits on one of the targets (54 of 332 tracked
--   rows within 0.4 m of target i alone, while the real ball is metres away), within d = 2 m, and
--   the iMPC dodges its own target with the rates saturated until it crashes. Oracle perception
--   (true identities) passes: 0.003 m closest, recovered 1.88 s. The same script with the throw at
--   3.0 s or 3.5 s passes (scripts/default.lua throws at 3 s) and at 4.5 s crashes the same way;
--   avoid_forward, too, shows the mislabelled target for 0.77 s after its pass but survives. rvs's
--   dodge is also mostly downward and sideways, not the paper's 1.3 m backward.
-- @known-failing: after a dodge that touches nothing, a target mislabelled as the obstacle makes
--   the drone tumble into the ground (altitude 0.03 m; never back under 0.3 m, bound 4.8 s)

scenario{ name = "avoid-backward", duration = 12, seed = 7 }
drone{ position = {0, 0, -1.5}, yaw_deg = 0 }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
-- The avoidance controller as in scripts/default.lua: the paper's weights and limits (d = 2 m,
-- Q_obs = 600) with N = 15 and the LQR terminal cost (with N = 4 the full simulation tumbles).
controller{ task = "avoid", horizon = 15, iterations = 3, safe_distance = 2.0, obstacle_weight = 600 }
hover{ offset = {-0.5, 0, 0} }

at(4.0, function()
  throw{ from = {5, 0, -1.6}, at = "drone", speed = 7.4, name = "ball" }
end)

expect{ no_collision = true, min_altitude = 0.3 }
expect{ recovered = {position_error = 0.3, within = 4.8, after_event = "ball"} }
