-- @title: Hover with two targets (model (2))
-- @paper: Sec. IV-E, Fig. 9 bounds with the second target of Figs. 11-12: with two targets the
--   heading is observable, so the drone holds position and heading without drift.
-- @figure: error < 0.07 m after 2.5 s; no drift (issue 6: world position within 0.07 m)
-- @bounds: position error < 0.07 m and direction error < 0.05 rad from t = 2.5 s (0.33 s stricter
--   than the paper, see hover_one_target.lua); "no drift": the horizontal world position stays
--   within 0.07 m of where it was at t = 2.5 s (expect{ max_drift }; camera, seed 7: 0.056 m).
-- @measured: (camera, seed 7) error under 0.07 m 1.71 s after the goal; from t = 2.5 s the error
--   stays <= 0.033 m, speed <= 0.04 m/s. The world position stays within 0.038 m and the yaw
--   within 0.4 deg over 17 s: no drift. Evaluation seeds 1000-1009: 7 of 10 pass (Wilson 95 %
--   40-89 %): seeds 1002 and 1007 hold 0.077 and 0.073 m (bound 0.07), seed 1003 drifts 0.070 m
--   (`tools/rvs report -j 2 --sweep 1000-1009 --only hover_two_targets`).
-- @differs: with the paper's heading weight on the chart's tilt coordinate (before TaskWeights'
--   heading/tilt, see src/control/impc.hpp) the heading weighed 10 and the drone crept 0.079 m
--   with 2.2 deg of yaw over the same 17 s - over the issue's 0.07 m.
-- @paper-preset: P_N = Q over the 0.24 s horizon leaves too little cost-to-go: on the model alone
--   (`rvs model-sim hover --preset paper --terminal weights`) the 0.5 m displacement decays with a
--   9 s time constant (0.25 m left after 6 s); in the simulation 0.38 m after 2.5 s (median; 0 of
--   10 pass). With the LQR terminal as the only change 6 of 10 pass, the others 0.071-0.093 m. No
--   plant, sensor or estimator parameter changes it (README, "The paper's controller as published";
--   oracle, seeds 1000-1009: `tools/rvs sweep scripts/paper/hover_two_targets.lua --repeat --runs
--   10 --base- seed 1000 -j 2 --perception oracle --set controller.preset=paper`).

scenario{ name = "hover-two-targets", duration = 20, seed = 7 }
drone{ position = {0, 0, -1.5}, yaw_deg = 0 }
camera{ rate_hz = 40 }  -- the paper's detection rate (rvs's default is 60)
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "hover" }
hover{ offset = {-0.5, 0, 0} }

expect{ no_collision = true, min_altitude = 0.3 }
expect{ position_error = {below = 0.07, after = 2.5} }
expect{ orientation_error = {below = 0.05, after = 2.5} }
expect{ max_drift = {below = 0.07, after = 2.5} }   -- "no drift": the world position stays within 0.07 m
