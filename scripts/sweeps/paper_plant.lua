-- Why does the paper's controller, as published, fail in rvs? The paper's episode 1
-- (scripts/paper/avoid_backward.lua: a ball from straight ahead at about 7.4 m/s, the dodge, the
-- return within 4.8 s) flown by controller{ preset = "paper" }, with ONE candidate cause varied per
-- run and everything else at rvs's defaults: the motor time constant, the rate loop's gain (its
-- bandwidth), the thrust-to-weight ratio, the body drag, the camera's latency and rate, how far it
-- sees the ball, and the measurement noise the filter's obstacle velocity is estimated from. The
-- throw itself varies a little (speed, launch height and side), as a person throws. Oracle
-- perception (fast; it keeps the camera's rate, latency, range and noise model). Sweep it:
--   rvs sweep scripts/sweeps/paper_plant.lua --runs 400 --base-seed 1000 -j 2 --out runs/paper_plant
--   rvs plot runs/paper_plant          (success and each expectation against every cause)
-- and the same with the one change that makes the published controller fly on its own model
-- (README, "The paper's controller as published"): --set controller.terminal=lqr.
-- Measured: the README's table under "The paper's controller as published" (evaluation seeds
-- 1000-1399).

scenario{ name = "paper-plant", kind = "sweep", duration = 10, seed = 1, perception = "oracle" }

drone{ position = {0, 0, -1.5}, yaw_deg = 0 }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ preset = "paper", task = "avoid" }
hover{ offset = {-0.5, 0, 0} }

-- rvs's defaults (README, airframe{} and camera{}): the value each cause takes when another varies.
local nominal = { kp = {35, 35, 20}, ki = {6, 6, 5}, drag = {0.25, 0.25, 0.1}, pixel_sigma = 0.5, disparity_sigma = 0.08 }

-- One cause per run, drawn first; a name starting with "_" is a draw `rvs plot` does not plot
-- (it picks which parameter this run varies, it is not one).
local cause = random.integer(1, 8, "_cause")
local airframe_keys, camera_keys = {}, {}
if cause == 1 then
  airframe_keys.motor_time_constant = random.uniform(0.005, 0.06, "motor_time_constant_s")
elseif cause == 2 then
  local scale = random.uniform(0.5, 2.0, "rate_gain_scale")   -- × the rate loop's Kp and Ki on roll and pitch
  airframe_keys.rate_kp = {nominal.kp[1] * scale, nominal.kp[2] * scale, nominal.kp[3]}
  airframe_keys.rate_ki = {nominal.ki[1] * scale, nominal.ki[2] * scale, nominal.ki[3]}
elseif cause == 3 then
  local thrust_to_weight = random.uniform(2.0, 5.0, "thrust_to_weight")
  airframe_keys.motor_max_thrust = thrust_to_weight * 0.9 * 9.81 / 4   -- 0.9 kg airframe, four motors
elseif cause == 4 then
  local scale = random.uniform(0.0, 2.0, "drag_scale")
  airframe_keys.linear_drag = {nominal.drag[1] * scale, nominal.drag[2] * scale, nominal.drag[3] * scale}
elseif cause == 5 then
  camera_keys.latency = random.uniform(0.0, 0.06, "camera_latency_s")
elseif cause == 6 then
  camera_keys.rate_hz = random.uniform(30, 90, "camera_rate_hz")
elseif cause == 7 then
  camera_keys.max_range = random.uniform(2.5, 6.0, "detection_range_m")
else
  local scale = random.uniform(0.0, 2.0, "measurement_noise_scale")
  camera_keys.pixel_sigma = nominal.pixel_sigma * scale
  camera_keys.disparity_sigma = nominal.disparity_sigma * scale
end
airframe(airframe_keys)
camera(camera_keys)

-- scripts/default.lua's throw (episode 1) with a thrower's variation.
local speed = random.uniform(7.0, 7.8, "_speed_mps")
local hand_up = random.uniform(0.0, 0.2, "_hand_height_m")
local hand_side = random.uniform(-0.15, 0.15, "_hand_side_m")
at(4.0, function()
  local p = drone.position()
  throw{ from = {p[1] + 4.5, p[2] + hand_side, p[3] - hand_up}, at = "drone", speed = speed, name = "ball" }
end)

expect{ would_hit = "ball" }
expect{ no_collision = true, min_altitude = 0.3 }
expect{ recovered = {position_error = 0.3, within = 4.8, after_event = "ball"} }
