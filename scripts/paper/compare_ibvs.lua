-- @title: Simulation: the IBVS baseline of ref. [6] (against the iMPC, compare_impc.lua)
-- @paper: Sec. IV-A, Figs. 3-5: the IBVS of [6] reaches 0.2 m of the goal after 5.6 s, the
--   robocentric method after 3.8 s, under the same input bounds; the paper puts the difference on
--   the cascade: IBVS commands an acceleration, and an attitude loop delays it.
-- @figure: IBVS [6] within 0.2 m after 5.6 s (robocentric: 3.8 s)
-- @setup: the layout, camera and goal of compare_impc.lua; controller{ law = "ibvs" }: image
--   moments of all four targets on a virtual, gravity-aligned image plane (src/control/ibvs.hpp),
--   an acceleration-level PD on the moments (the filter's velocity for the D term, as the iMPC
--   uses it) and a cascaded attitude loop; commands clamped to the iMPC's hover bounds.
--   Gains (camera, seed 7; k_position, k_velocity in 1/s^2, 1/s, attitude loop in 1/s): (2.25, 3, 6):
--   3.07 s; (4, 4, 8), the default: 2.47 s; (6.25, 5, 10): 2.44 s; (9, 6, 12): 2.84 s (the tilt
--   limit and rate bounds saturate; faster gains overshoot).
-- @bounds: converges: position error < 0.2 m within 10 s of the goal being set, and < 0.1 m from t =
--   8 s; slower than the iMPC (tests/paper: paper.ibvs_slower_than_impc compares the two runs).
-- @measured: (camera, seed 7) within 0.2 m 2.47 s after the goal (iMPC: 1.91 s); final error 0.029 m.
-- @differs: the IBVS is faster than the paper's (2.47 s vs 5.6 s), as the iMPC is (1.91 vs 3.8 s);
--   [6] is an NMPC on the moment dynamics with a robust tube, rvs's baseline is the simpler PD
--   servo law with the same features and the same cascade. Its best gains still leave it 1.3x slower
--   than the iMPC: the cascade must tilt before it accelerates, the iMPC commands the tilt rate itself.

scenario{ name = "compare-ibvs", duration = 10, seed = 7 }
drone{ position = {-1, -0.6, -3} }
camera{ tilt_deg = 90, position = {0, 0, 0.05}, rate_hz = 40 }  -- the paper's detection rate
targets{ {position = {0.3, -0.2, -0.05}, radius = 0.05}, {position = {-0.3, -0.2, -0.05}, radius = 0.05},
         {position = {0.3, 0.2, -0.05}, radius = 0.05}, {position = {-0.3, 0.2, -0.05}, radius = 0.05} }
controller{ task = "hover", law = "ibvs" }
hover{ goal = {0, 0, -1} }

expect{ no_collision = true, min_altitude = 0.3 }
expect{ reached = {position_error = 0.2, within = 10} }
expect{ position_error = {below = 0.1, after = 8.0} }
