-- @title: Consistent lateral push
-- @paper: Sec. IV-E, Figs. 11-12. Hovering before two targets, the drone is poked sideways with a
--   pole: the position error reaches 0.45 m and the direction error ~0.28 rad; after the release it
--   is back under 0.15 m and 0.05 rad after 8.6 s.
-- @figure: peak 0.45 m / 0.28 rad; recovered (0.15 m, 0.05 rad) 8.6 s after release
-- @setup: a world-frame force of 2.7 N along +y (sideways; 0.31 of the weight) at the centre of
--   mass for 2.5 s from t = 5 s, chosen so that the peak position error lands near 0.45 m.
-- @bounds: recovered (0.15 m, 0.05 rad) within 8.6 s of the release.
-- @measured: (camera, seed 7) peak position error 0.455 m and direction error 0.34 rad (the roll
--   that holds the push, ~0.3 rad, plus a little yaw); recovered (0.15 m, 0.05 rad) 1.86 s after
--   the release (bound 8.6 s).
-- @differs: rvs recovers ~4.6x faster than the paper's 8.6 s. Until the iMPC weighed the target
--   direction by heading and tilt (src/control/impc.hpp, TaskWeights) the paper's r weights (180,
--   10) sat on chart coordinates, and for a pair in front of the camera the chart puts the tilt
--   first: the heading weighed 10, the iMPC answered the push with a yaw (a yaw rate moves the
--   target sideways in B at once), swung around the targets (1.3 m sideways, yaw -0.52 rad), and the
--   heading then took 10.72 s to come back along the slow circle mode. With 180 on the heading the
--   peak direction error (0.34 rad) is the paper's 0.28 rad plus the slightly larger push; the
--   paper's slower return suggests its drone drifted more along that circle than rvs's does.
-- @paper-preset: the hover iMPC's P_N = Q returns as slowly as in the hover experiments (on the
--   model alone the 0.5 m hover displacement decays with a 9 s time constant): 0 of 10 recover
--   within 8.6 s. With the LQR terminal as the only change 10 of 10 pass. No plant, sensor or
--   estimator parameter changes it (README, "The paper's controller as published"; oracle, seeds
--   1000-1009: `tools/rvs sweep scripts/paper/push_lateral.lua --repeat --runs 10 --base-seed 1000
--   -j 2 --perception oracle --set controller.preset=paper`).

scenario{ name = "push-lateral", duration = 25, seed = 7 }
drone{ position = {0, 0, -1.5}, yaw_deg = 0 }
camera{ rate_hz = 40 }  -- the paper's detection rate (rvs's default is 60)
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "hover" }
hover{ offset = {-0.5, 0, 0} }

at(5.0, function()
  push{ force = {0, 2.7, 0}, frame = "world", duration = 2.5, name = "push" }
end)

expect{ no_collision = true, min_altitude = 0.3 }
expect{ recovered = {position_error = 0.15, orientation_error = 0.05, within = 8.6, after_event = "push"} }
