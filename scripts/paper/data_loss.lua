-- @title: Temporary loss of the targets
-- @paper: Sec. IV-D, Fig. 7: in the hand-held estimation test the targets were lost from 35 s to 37
--   s; the estimate bridged the gap and converged again. Here the same 2 s loss while hovering.
-- @figure: targets lost 2 s (35-37 s): the estimate bridges the gap (issue 6: back to hover bounds
--   within 2 s)
-- @setup: both targets hidden from the camera (dropout{}) for 2 s from t = 5 s.
-- @bounds: no divergence: position error < 0.15 m from t = 5 s (the loss) on, the gap included;
--   back under the hover bound 0.07 m within 2 s of the end of the gap (a dropout event ends when
--   the targets show again).
-- @measured: (camera, seed 7) targets unseen 2.03 s; during the gap the error stays <= 0.031 m (the
--   estimate, predicted from the IMU alone, is off by <= 0.022 m) and the drone is within the hover
--   bound again as soon as the targets are back (0 s).
-- @differs: a hover is easy to bridge: the paper's gap was during hand-held motion (Fig. 7). The 2
--   s of IMU-only prediction cost 0.02 m here, with the simulated IMU's noise and biases.
-- @paper-preset: the hover iMPC's P_N = Q returns as slowly as in the hover experiments (on the
--   model alone the 0.5 m hover displacement decays with a 9 s time constant): 0 of 10 back under
--   0.07 m within 2 s of the gap (0.30 m from 5 s, median). With the LQR terminal as the only
--   change 10 of 10 pass. No plant, sensor or estimator parameter changes it (README, "The paper's
--   controller as published"; oracle, seeds 1000-1009: `tools/rvs sweep scripts/paper/data_loss.lua
--   --repeat --runs 10 --base-seed 1000 -j 2 --perception oracle --set controller.preset=paper`).

scenario{ name = "data-loss", duration = 14, seed = 7 }
drone{ position = {0, 0, -1.5}, yaw_deg = 0 }
camera{ rate_hz = 40 }  -- the paper's detection rate (rvs's default is 60)
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "hover" }
hover{ offset = {-0.5, 0, 0} }

at(5.0, function()
  dropout{ target = "all", duration = 2.0, name = "loss" }
end)

expect{ no_collision = true, min_altitude = 0.3 }
expect{ position_error = {below = 0.15, after = 5.0} }
expect{ recovered = {position_error = 0.07, within = 2.0, after_event = "loss"} }
