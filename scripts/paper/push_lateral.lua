-- @title: Consistent lateral push
-- @paper: Sec. IV-E, Figs. 11-12. Hovering before two targets, the drone is poked sideways with a
--   pole: the position error reaches 0.45 m and the direction error ~0.28 rad; after the release it
--   is back under 0.15 m and 0.05 rad after 8.6 s.
-- @figure: peak 0.45 m / 0.28 rad; recovered (0.15 m, 0.05 rad) 8.6 s after release
-- @setup: a world-frame force of 2.4 N along +y (sideways; 0.27 of the weight) at the centre of
--   mass for 2.5 s from t = 5 s, chosen so that the peak position error lands near 0.45 m.
-- @bounds: recovered (0.15 m, 0.05 rad) within 8.6 s of the release.
-- @measured: (camera, seed 7) peak position error 0.45 m (|dp| x 0.30, y 0.19, z 0.29 m) and
--   direction error 0.60 rad. After the release the position is back under 0.15 m in 1.15 s, but
--   the direction error needs 10.72 s to stay under 0.05 rad: recovered 10.72 s > 8.6 s.
-- @differs: the heading. A sideways push moves the target along body y, and through dp/dt = -w x p
--   a yaw rate moves it by w_z p_x (p_x = 2 m) at once, while translating needs a tilt first: the
--   iMPC answers with a yaw (commanded -0.27 to -0.13 rad/s during the push, which the simulated
--   rate loop follows within 0.01 rad/s) and the drone swings around the targets, 1.3 m sideways in
--   the world, yaw -0.52 rad at the release (the paper: 0.28 rad). The heading then returns along
--   the slow "circle" mode (tau ~ 4 s; from the paper's 0.28 rad -> 0.05 rad in 8.6 s, tau ~ 5 s),
--   so the miss comes from the doubled peak, not a slower return. Perception is not the cause
--   (oracle perception: 10.43 s), nor the yaw-rate bound (|w_z| <= 0.1 rad/s: 10.67 s), nor the
--   target layout (target i on the axis: 10.93 s). The paper's pole pushed the airframe to a
--   displacement rather than with a steady force and probably also held its heading.
-- @known-failing: recovered (0.15 m, 0.05 rad) after 10.72 s, bound 8.6 s: the heading (0.60 rad
--   peak, paper 0.28 rad) returns slowly

scenario{ name = "push-lateral", duration = 25, seed = 7 }
drone{ position = {0, 0, -1.5}, yaw_deg = 0 }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "hover" }
hover{ offset = {-0.5, 0, 0} }

at(5.0, function()
  push{ force = {0, 2.4, 0}, frame = "world", duration = 2.5, name = "push" }
end)

expect{ no_collision = true, min_altitude = 0.3 }
expect{ recovered = {position_error = 0.15, orientation_error = 0.05, within = 8.6, after_event = "push"} }
