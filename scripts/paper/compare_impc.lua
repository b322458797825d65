-- @title: Simulation: the robocentric iMPC (against IBVS, compare_ibvs.lua)
-- @paper: Sec. IV-A, Figs. 3-5: the task of ref. [6] (Zhang, Shi, Sheng 2021): start at (-1, -0.6,
--   -3) in the world, hover at (0, 0, -1) over four coplanar targets; the robocentric method is
--   within 0.2 m after 3.8 s, the IBVS of [6] after 5.6 s, under the same input bounds.
-- @figure: within 0.2 m after 3.8 s (IBVS [6]: 5.6 s)
-- @setup: the camera looks straight down (camera{ tilt_deg = 90 }), as in [6]; four 5 cm balls on
--   the ground in a 0.6 m x 0.4 m rectangle (a square has no principal axis, which the IBVS's yaw
--   feature needs; both scripts use the same layout). The goal is a taught view: hover{ goal = … }
--   gives the flight computer the targets' positions in B at the goal pose, so the iMPC's p_h is
--   target i from there and r_h points at target j. Task hover (model (2)) with the paper's hover
--   weights and bounds; the filter uses targets i and j, the other two are seen but unused.
-- @bounds: position error (world distance to the goal) < 0.2 m within 3.8 s of the goal being set
--   (t = 0.33 s, when the filter is up and control starts; the same for both controllers).
-- @measured: (camera, seed 7) within 0.2 m 1.91 s after the goal was set; final error 0.017 m.
--   The dive is steep (1.3 m down in 0.8 s) and the tilt takes two of the four targets out of view
--   for a while; targets i and j stay tracked.
-- @differs: both controllers are faster than in the paper (1.91 s vs 3.8 s); the ratio to the IBVS
--   baseline is similar (rvs: IBVS 1.3x slower at its best gains, paper 1.5x). The paper's iMPC
--   ran with the paper's hover weights as well; its simulation details (supplementary Sec. V) are
--   not available here.
-- @paper-preset: P_N = Q from a start metres from the goal: the hover iMPC has too little cost-to-
--   go and the drone ends on the ground (0 of 10; final error 16 m, median). With the LQR terminal
--   as the only change 7 of 10 pass. Oracle, seeds 1000-1009 (README, "The paper's controller as
--   published").

scenario{ name = "compare-impc", duration = 10, seed = 7 }
drone{ position = {-1, -0.6, -3} }
camera{ tilt_deg = 90, position = {0, 0, 0.05}, rate_hz = 40 }  -- the paper's detection rate
-- Listed in the order the camera names them at first sight: left to right in the image (image x is
-- body y), top to bottom (the image top is forward). Targets i and j are the left column.
targets{ {position = {0.3, -0.2, -0.05}, radius = 0.05}, {position = {-0.3, -0.2, -0.05}, radius = 0.05},
         {position = {0.3, 0.2, -0.05}, radius = 0.05}, {position = {-0.3, 0.2, -0.05}, radius = 0.05} }
controller{ task = "hover", law = "impc" }
hover{ goal = {0, 0, -1} }

expect{ no_collision = true, min_altitude = 0.3 }
expect{ reached = {position_error = 0.2, within = 3.8} }
expect{ position_error = {below = 0.07, after = 6.0} }
