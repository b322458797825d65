-- @title: Avoidance, episode 3 (sideward)
-- @paper: Sec. IV-F and supplementary Sec. VI.2: the drone moves sideways to avoid the ball and is
--   back at the hover position within 2.68 s. (The geometry of the throw is only in the video.)
-- @figure: moves sideways; no collision; back at the hover position within 2.68 s
-- @setup: the ball comes from straight ahead (3 m, between the two targets) aimed 0.1 m to the
--   right of the drone's centre at 7.4 m/s: it would hit the right arms of a drone that stays put
--   (undisturbed miss -0.002 m, expect{ would_hit }); the obstacle cost's gradient points left, so
--   the drone dodges sideways.
-- @bounds: the throw would hit; no collision, altitude >= 0.3 m, recovered (position error < 0.3 m,
--   as in episode 1) within 2.68 s of the throw.
-- @measured: (camera, seed 7) the drone moves 0.85 m left (and 0.23 m back) within 1 s of the throw;
--   the ball passes 0.167 m from its hull; back under 0.3 m 1.97 s after the throw (bound 2.68 s),
--   no contact (seed 7, before the 30 ms actuation-delay default; with the dodge's climb start,
--   damped rate steps and floor it dodges 1.12 m up, 0.351 m from the hull, back in 1.77 s).
--   Evaluation seeds 1000-1009,
--   with it: 10 of 10 pass (Wilson 95 % 72-100 %), closest approach median 0.127 m (`tools/rvs sweep scripts/paper/avoid_sideward.lua --repeat --runs 10
--   --base-seed 1000 -j 2`).
-- @differs: The throw's geometry is a guess (the paper has it only in its video). The previous aim
--   (0.35 m to the right) missed a drone that stayed put by 0.157 m: its no-collision verdict could
--   not fail. Two fixes made
--   this episode pass. (1) After the dodge target i came back alone where target j had last been
--   seen and was named j by pixel continuity; when j showed up it was born as an obstacle 0.5 m
--   beside the target, and the iMPC kept dodging it. The tracker now re-identifies a target beyond
--   its pixel gate when the pair's separation and direction vouch for it (tests/perception:
--   ALoneTargetNamedAfterItsPartnerIsRenamed...). (2) The avoidance iMPC chattered between its rate
--   bounds on the way back (it failed on every tuning seed); the hover iMPC now flies the return
--   (FlightComputerSettings::recovery; see avoid_backward.lua).
-- rvs's avoidance controller as shipped (rvs_avoid_settings() in src/flight_computer/
-- flight_computer.hpp): the paper's weights, limits, d = 2 m and Q_obs = 600, N_iter = 3, with a
-- longer horizon and the LQR terminal cost (the paper's N = 4 tumbles the full simulation); while no
-- ball approaches, the hover iMPC flies (controller{ recovery = "hover" }, the default).
-- @paper-preset: P_N = Q over the 80 ms horizon: the avoidance iMPC dodges but has no cost-to-go to
--   fly back with, and the drone falls to the ground (0 of 10; on the model alone it tumbles, 134 m
--   from the hover point 6 s after the throw: `rvs model-sim avoid --preset paper`). No plant,
--   camera or estimator parameter changes it (scripts/sweeps/paper_plant.lua: 0 of 800). With the
--   LQR terminal 3 of 10 pass, with it and N = 20 1, with it and the 30 ms command-lag prediction
--   4: the N = 4 iMPC's high gain against a real rate loop and motors (its hover alone stays up on
--   6 of 10 seeds). Oracle, seeds 1000-1009 (README, "The paper's controller as published").

scenario{ name = "avoid-sideward", duration = 12, seed = 7 }
drone{ position = {0, 0, -1.5}, yaw_deg = 0 }
camera{ rate_hz = 40 }  -- the paper's detection rate (rvs's default is 60)
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
-- rvs's avoidance controller as shipped (rvs_avoid_settings() in src/flight_computer/
-- flight_computer.hpp): the paper's weights, limits, d = 2 m and Q_obs = 600, N_iter = 3, with a
-- longer horizon and the LQR terminal cost (the paper's N = 4 tumbles the full simulation).
controller{ task = "avoid", safe_distance = 2.0, obstacle_weight = 600 }
hover{ offset = {-0.5, 0, 0} }

at(4.0, function()
  local p = drone.position()
  throw{ from = {p[1] + 3.0, p[2], p[3] - 0.1}, at = {p[1], p[2] + 0.1, p[3]}, speed = 7.4, name = "ball" }
end)

expect{ would_hit = "ball" }
expect{ no_collision = true, min_altitude = 0.3 }
expect{ recovered = {position_error = 0.3, within = 2.68, after_event = "ball"} }
