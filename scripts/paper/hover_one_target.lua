-- @title: Hover with one target (model (1))
-- @paper: Sec. IV-E, Figs. 9 and 10. One tennis ball on a bracket; p_h = p0 - 0.5 e1. The position
--   error falls below 0.07 m after 2.5 s and stays there, velocity below 0.1 m/s; the heading is
--   unobservable with one target, so the drone drifts freely along a horizontal circle around the
--   target (Fig. 10: right to left from 54 s to 60 s).
-- @figure: error < 0.07 m after 2.5 s, then < 0.07 m and < 0.1 m/s; drifts freely on a horizontal
--   circle
-- @bounds: position error < 0.07 m from t = 2.5 s (the paper counts from the start of the
--   convergence; rvs takes the goal ~0.33 s after t = 0, so this is 0.33 s stricter); speed
--   < 0.1 m/s from t = 2.5 s. The drift along the circle is free (one target) and not bounded.
-- @measured: (camera, seed 7) error under 0.07 m 1.72 s after the goal (0.035 m max from t = 2.5 s
--   on, speed <= 0.04 m/s). The heading drifts freely: -0.12 rad (6.4 deg) of yaw over 22 s, the
--   drone sliding 0.22 m along the circle while its horizontal distance to the target stays
--   1.973-2.010 m.
-- @differs: rvs converges faster (1.7 s vs 2.5 s) and drifts more slowly along the circle than the
--   paper's Fig. 10 (there right to left within 6 s): in rvs only a small steady yaw-rate command
--   (~-0.005 rad/s) turns it, which nothing corrects since with one target the heading is neither
--   observed nor penalised; the real drone also had air currents.
-- @paper-preset: P_N = Q over the 0.24 s horizon leaves too little cost-to-go: on the model alone
--   (`rvs model-sim hover --preset paper --terminal weights`) the 0.5 m displacement decays with a
--   9 s time constant (0.25 m left after 6 s); in the simulation 0.39 m after 2.5 s (median; 0 of
--   10 pass). With the LQR terminal as the only change 5 of 10 pass, the others 0.07-0.11 m. No
--   plant, sensor or estimator parameter changes it (README, "The paper's controller as published";
--   oracle, seeds 1000-1009: `tools/rvs sweep scripts/paper/hover_one_target.lua --repeat --runs 10
--   --base- seed 1000 -j 2 --perception oracle --set controller.preset=paper`).

scenario{ name = "hover-one-target", duration = 25, seed = 7 }
drone{ position = {0, 0, -1.5}, yaw_deg = 0 }
camera{ rate_hz = 40 }  -- the paper's detection rate (rvs's default is 60)
targets{ {position = {2.5, 0, -1.5}} }
controller{ task = "hover-one" }          -- the paper's hover weights, N = 12, N_iter = 1
hover{ offset = {-0.5, 0, 0} }            -- p_h = p0 - 0.5 e1

expect{ no_collision = true, min_altitude = 0.3 }
expect{ position_error = {below = 0.07, after = 2.5} }
expect{ max_speed = {below = 0.1, after = 2.5} }   -- the paper's "velocity below 0.1 m/s"
