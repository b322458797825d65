-- How fast a ball can rvs dodge? The paper's episode 1 (a ball from straight ahead, between the
-- targets, aimed at the hovering drone) at a random speed of 4-14 m/s. Sweep it:
--   rvs sweep scripts/sweeps/speed_front.lua --runs 400 -j 2 --out runs/speed_front
--   rvs plot runs/speed_front                       (success rate against speed)
-- and with the paper's horizon: --set controller.horizon=4. Oracle perception (fast); pass
-- --perception camera for the rendered pipeline. Each run replays alone with --seed S.
-- Measured (oracle, evaluation seeds 1000-1399, 400 runs; a contact in the physics counts):
--   99.5 % (Wilson 95 % 98.2-99.9 %), closest approach median 0.625 m, 5th percentile 0.282 m;
--   by speed: 4-6 m/s 100 % (96-100), 6-8 m/s 100 % (96-100), 8-10 m/s 98 % (91-99), 10-12 m/s
--   100 % (95-100), 12-14 m/s 100 % (95-100); both failures dodge (0.55, 0.57 m) but dive to 0.23
--   and 0.27 m. That is with the floor's braking distance and the tilt ceiling (the same 99.5 %,
--   median 0.631 m, without them), the 60 Hz camera rate, the throw's instant drawn over 3.0-3.1 s and the dodge's climb
--   start, damped rate steps and floor; before them: 98.2 % (96.4-99.1 %), median 0.301 m, 12-14
--   m/s 96 %. With the miss measured at the horizon's end: 97.5 %
--   (95.5-98.6 %), 12-14 m/s 91 %. Before the ballistic miss, the 22 m/s² thrust bound and
--   the hover iMPC flying the approach: 92.0 % (88.9-94.3 %), median 0.207 m; before the
--   predicted-miss default: 89.0 % (85.6-91.7 %); before the 30 ms actuation-delay default: 86.5 %.
--   `tools/rvs sweep scripts/sweeps/speed_front.lua --runs 400 --base-seed 1000 -j 2`
-- While the controller was tuned (seeds 1-200, physics contacts not yet collisions) it read 95 %;
-- the README's "Why the defaults are what they are" has those tuning figures.

scenario{ name = "speed-front", kind = "sweep", duration = 8, seed = 1, perception = "oracle" }

drone{ position = {0, 0, -1.5}, yaw_deg = 0 }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "avoid" }
hover{ offset = {-0.5, 0, 0} }

local speed = random.uniform(4, 14, "speed_mps")
-- As scripts/default.lua (episode 1): at t = 3 s, from 5 m ahead and 0.1 m above the drone; a slow
-- ball starts closer so that its arc can still reach.
local distance = math.min(5.0, 0.9 * speed * speed / 9.81)

-- The throw's instant, drawn over 0.1 s: a person's throw keeps no time with the camera's frames or
-- the controller's solves, and the dodge depends on that phase (a throw at the very tick where a
-- frame and a solve fall together was measured markedly worse: README, "Tuning and evaluation
-- seeds"). Drawn last, so that the throw's geometry for a seed is what it was.
local throw_time = random.uniform(3.0, 3.1, "throw_time_s")
at(throw_time, function()
  local p = drone.position()
  throw{ from = {p[1] + distance, p[2], p[3] - 0.1}, at = "drone", speed = speed, name = "ball" }
end)

expect{ no_collision = true }
expect{ min_altitude = 0.3 }
