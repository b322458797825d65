-- @title: Consistent forward push
-- @paper: Sec. IV-E, Figs. 15-16. Pushed towards the targets, the position error along the body x
--   axis reaches 0.42 m while the orientation is only slightly perturbed; after the release the
--   drone is back under 0.15 m and 0.05 rad in 1.9 s.
-- @figure: peak 0.42 m along body x, orientation slightly perturbed; recovered (0.15 m, 0.05 rad)
--   1.9 s after release
-- @setup: a world-frame force of 1.9 N along +x (towards the targets; 0.22 of the weight) for 2 s
--   from t = 5 s, chosen so that the peak |dp_x| lands near 0.42 m.
-- @bounds: recovered (0.15 m, 0.05 rad) within 1.9 s of the release.
-- @measured: (camera, seed 7) peak |dp_x| 0.41 m (|dp| 0.57 m: the drone pitches back 0.22 rad
--   against the push, which moves the target 0.44 m along body z) and direction error 0.16 rad.
--   Position back under 0.15 m 1.02 s after the release, direction under 0.05 rad only after 4.25
--   s: recovered 4.25 s > 1.9 s.
-- @differs: the heading again. The goal is on target i, which hangs 0.25 m left of the camera axis
--   (p_h = (2.0, -0.25, 0)); through dp/dt = -w x p a yaw rate moves p_x by w_z p_y, so the iMPC
--   answers the push's p_x error partly with a steady yaw (-0.075 rad/s for the whole 2 s, followed
--   exactly by the simulated rate loop): 0.16 rad at the release, then the slow heading return (tau
--   ~ 4 s); oracle perception: 4.52 s. With target i on the axis (targets at y = 0 and 0.5 m) the
--   same push gives no yaw (0.005 rad) and recovers in 1.03 s, inside the paper's 1.9 s. The
--   paper's drone stayed "only slightly perturbed": its Pixhawk yaw loop (rotor-drag torque on a
--   Q250) probably does not follow such small yaw-rate commands, or its bracket put target i
--   straight ahead.
-- @known-failing: recovered (0.15 m, 0.05 rad) after 4.25 s, bound 1.9 s: the iMPC yaws against the
--   push (0.16 rad) and the heading returns slowly

scenario{ name = "push-forward", duration = 16, seed = 7 }
drone{ position = {0, 0, -1.5}, yaw_deg = 0 }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "hover" }
hover{ offset = {-0.5, 0, 0} }

at(5.0, function()
  push{ force = {1.9, 0, 0}, frame = "world", duration = 2.0, name = "push" }
end)

expect{ no_collision = true, min_altitude = 0.3 }
expect{ recovered = {position_error = 0.15, orientation_error = 0.05, within = 1.9, after_event = "push"} }
