-- How fast a ball can rvs dodge? The paper's episode 1 (a ball from straight ahead, between the
-- targets, aimed at the hovering drone) at a random speed of 4-14 m/s. Sweep it:
--   rvs sweep scripts/sweeps/speed_front.lua --runs 400 -j 2 --out runs/speed_front
--   rvs plot runs/speed_front                       (success rate against speed)
-- and with the paper's horizon: --set controller.horizon=4. Oracle perception (fast); pass
-- --perception camera for the rendered pipeline. Each run replays alone with --seed S.
-- Measured (oracle, 200 runs each, seeds 1-200, 2026-12-13): success (no contact, never below 0.3 m)
--   N = 20 (rvs_avoid_settings, hover recovery, 2026-12-13 session 4): 95 %; 7.4 +- 0.5 m/s 24/24
--   N = 20 with recovery = "avoid" (the avoidance iMPC flies the return too): 93 %; 24/24; every
--           1 m/s bin from 4 to 8 m/s 100 %, 8-9 87 %, 9-11 >= 96 %, 11-12 78 %, 12-13 94 %, 13-14 83 %
--   (the N = 15 and N = 4 rows are from before the hover recovery)
--   N = 15: 81 %; 7.4 +- 0.5 m/s 19/24 (79 %); >= 90 % only at 4-6 and 10-11 m/s
--   N = 4 (the paper's): 22.5 %; 7.4 +- 0.5 m/s 13/24 (54 %); no bin reaches 90 %

scenario{ name = "speed-front", kind = "sweep", duration = 8, seed = 1, perception = "oracle" }

drone{ position = {0, 0, -1.5}, yaw_deg = 0 }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "avoid" }
hover{ offset = {-0.5, 0, 0} }

local speed = random.uniform(4, 14, "speed_mps")
-- As scripts/default.lua (episode 1): at t = 3 s, from 5 m ahead and 0.1 m above the drone; a slow
-- ball starts closer so that its arc can still reach.
local distance = math.min(5.0, 0.9 * speed * speed / 9.81)

at(3.0, function()
  local p = drone.position()
  throw{ from = {p[1] + distance, p[2], p[3] - 0.1}, at = "drone", speed = speed, name = "ball" }
end)

expect{ no_collision = true }
expect{ min_altitude = 0.3 }
