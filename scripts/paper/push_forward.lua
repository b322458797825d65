-- @title: Consistent forward push
-- @paper: Sec. IV-E, Figs. 15-16. Pushed towards the targets, the position error along the body x
--   axis reaches 0.42 m while the orientation is only slightly perturbed; after the release the
--   drone is back under 0.15 m and 0.05 rad in 1.9 s.
-- @figure: peak 0.42 m along body x, orientation slightly perturbed; recovered (0.15 m, 0.05 rad)
--   1.9 s after release
-- @setup: a world-frame force of 1.9 N along +x (towards the targets; 0.22 of the weight) for 2 s
--   from t = 5 s, chosen so that the peak |dp_x| lands near 0.42 m.
-- @bounds: recovered (0.15 m, 0.05 rad) within 1.9 s of the release.
-- @measured: (camera, seed 7) peak |dp_x| 0.42 m (|dp| 0.57 m: the drone pitches back against the
--   push, which moves the target along body z) and direction error 0.04 rad ("only slightly
--   perturbed"); recovered (0.15 m, 0.05 rad) 1.02 s after the release (bound 1.9 s).
-- @differs: before the iMPC weighed the target direction by heading and tilt (src/control/
--   impc.hpp, TaskWeights), the paper's heading weight of 180 sat on the tilt for this layout; the
--   iMPC then answered the push with a steady yaw (target i hangs 0.25 m off the axis, so a yaw
--   rate moves p_x by w_z p_y): 0.16 rad at the release and 4.25 s to recover.
-- @paper-preset: the hover iMPC's P_N = Q returns as slowly as in the hover experiments (on the
--   model alone the 0.5 m hover displacement decays with a 9 s time constant): 0 of 10 recover
--   within 1.9 s. With the LQR terminal as the only change 10 of 10 pass. No plant, sensor or
--   estimator parameter changes it (README, "The paper's controller as published"; oracle, seeds
--   1000-1009: `tools/rvs sweep scripts/paper/push_forward.lua --repeat --runs 10 --base-seed 1000
--   -j 2 --perception oracle --set controller.preset=paper`).

scenario{ name = "push-forward", duration = 16, seed = 7 }
drone{ position = {0, 0, -1.5}, yaw_deg = 0 }
camera{ rate_hz = 40 }  -- the paper's detection rate (rvs's default is 60)
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "hover" }
hover{ offset = {-0.5, 0, 0} }

at(5.0, function()
  push{ force = {1.9, 0, 0}, frame = "world", duration = 2.0, name = "push" }
end)

expect{ no_collision = true, min_altitude = 0.3 }
expect{ recovered = {position_error = 0.15, orientation_error = 0.05, within = 1.9, after_event = "push"} }
