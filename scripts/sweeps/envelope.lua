-- The avoidance envelope: one ball thrown at the hovering drone from a random direction —
-- from the front, the sides or from above — at a random speed of 4–12 m/s, from 5 m away. Sweep it:
--   rvs sweep scripts/sweeps/envelope.lua --runs 1000 -j 2 --out runs/envelope
-- Each run draws speed, azimuth and elevation from its own seed (summary.json "parameters"), so any
-- run replays alone with `rvs run scripts/sweeps/envelope.lua --seed S`.
-- Oracle perception keeps a run at ~0.3 s; pass --perception camera for the rendered pipeline.
-- Measured (oracle, evaluation seeds 1000-1299, 300 runs; a contact in the physics counts):
--   20.3 % (Wilson 95 % 16.2-25.2 %), closest approach median 0.000 m. The elevation decides:
--   level throws (0-15 deg) 45 % (36-55 %), 15-30 deg 11 % (6-19 %), 30-45 deg 3 % (1-9 %):
--   above 28 deg the ball starts outside the camera's vertical field of view and is seen late.
--   Of the 33 throws a drone staying put would have had in view for 0.3 s, all 33 are dodged. All
--   239 failures are contacts. That is with the floor's braking distance and the tilt ceiling
--   (20.0 % and 32 of 33 without them), the 60 Hz camera rate, the throw's instant drawn over
--   3.0-3.1 s and the dodge's climb start, damped rate steps and floor; before those 18.7 %
--   (14.7-23.5 %). With the miss measured at the horizon's end: 17.0 %
--   (13.2-21.7 %). Before the ballistic miss, the 22 m/s² thrust bound and the
--   hover iMPC flying the approach: 17.7 % (13.8-22.4 %); before the predicted-miss default:
--   17.3 % (13.5-22.0 %).
--   `tools/rvs sweep scripts/sweeps/envelope.lua --runs 300 --base-seed 1000 -j 2`
-- While the controller was tuned (seeds 1-300, physics contacts not yet collisions) it read 52 %.

scenario{ name = "envelope", kind = "sweep", duration = 7, seed = 1, perception = "oracle" }

drone{ position = {0, 0, -1.5}, yaw_deg = 0 }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "avoid" }
hover{ offset = {-0.5, 0, 0} }

local speed = random.uniform(4, 12, "speed_mps")
local azimuth = random.uniform(-90, 90, "azimuth_deg")     -- 0: from straight ahead; ±90: from the sides
local elevation = random.uniform(0, 45, "elevation_deg")   -- 0: level; 45: from above
-- A ball this slow reaches at most v²/g (at 45°); slow throws start closer so every draw can reach.
local distance = math.min(5.0, 0.9 * speed * speed / 9.81)

local az, el = math.rad(azimuth), math.rad(elevation)
-- World NED: the drone faces +x (north); "above" is -z. Aimed at where the drone is at the throw,
-- drag included; slower balls arc more.
local from = { distance * math.cos(el) * math.cos(az),
               distance * math.cos(el) * math.sin(az),
               -1.5 - distance * math.sin(el) }

-- From t = 3 s, as in scripts/default.lua: the drone has settled at p_h (at 2.5 s it is still closing
-- the 0.5 m hover excitation, which cost 10-25 points of success in every speed bin).
-- The throw's instant, drawn over 0.1 s: a person's throw keeps no time with the camera's frames or
-- the controller's solves, and the dodge depends on that phase (a throw at the very tick where a
-- frame and a solve fall together was measured markedly worse: README, "Tuning and evaluation
-- seeds"). Drawn last, so that the throw's geometry for a seed is what it was.
local throw_time = random.uniform(3.0, 3.1, "throw_time_s")
at(throw_time, function()
  throw{ from = from, at = "drone", speed = speed, name = "ball" }
end)

expect{ no_collision = true }
expect{ min_altitude = 0.3 }
