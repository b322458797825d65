-- Throws as a person makes them at the hovering drone, from anywhere in front: within ±30° of the
-- optical axis and 0–20° of elevation, 4–14 m/s, launched 3.5–6 m away (a slow ball closer, so its
-- arc can reach) with random height and side offsets of the hand, aimed at the drone with a
-- thrower's scatter (σ = 0.1 m on each axis). Camera perception. Sweep it:
--   rvs sweep scripts/sweeps/front_cone.lua --runs 400 --base-seed 1000 -j 2 --out runs/front_cone
--   rvs plot runs/front_cone                      (success rate against each drawn parameter)
-- The scatter makes some throws miss a drone that stays put: the sweep counts those apart
-- ("threats" in summary.json), and the dodge's rate is over the throws that would have hit.
-- Measured (camera, evaluation seeds 1000-1399, 400 runs, of which 291 real threats):
--   97.3 % dodged (Wilson 95 % 94.7-98.6 %), closest approach median 0.624 m over the threats;
--   4-6 m/s 90 % (82-95), 6-8 m/s 99 % (69 of 70; 92-100), 8-10 m/s 100 % (93-100), 10-12 m/s
--   100 % (93-100), 12-14 m/s 100 % (41 of 41; 91-100). Over the 174 threats a drone staying put
--   would have had in view for 0.3 s as they closed in: 100 % (97.8-100 %). All 8 failures are
--   contacts with slow lobs (4-6.4 m/s, 16-20 deg up) that no frame shows for more than 41 ms
--   (five never seen): they climb out of the 28 deg half-height of the view and come back only at
--   the drone. No dodge goes below 0.3 m above the ground, and every one is back under 0.3 m of
--   the hover point within 4.8 s. A contact reads as a mesh clearance of -5 to +5 mm however
--   straight the hit: the physics stops the ball at the hull, so the clearance of a failure says
--   nothing about how near a miss it was.
--   `tools/rvs sweep scripts/sweeps/front_cone.lua --runs 400 --base-seed 1000 -j 2`.
-- The controller's history on these seeds (README, "Where rvs stands"): 71.3 % before the 30 ms
-- actuation delay, 80.8 % before the predicted miss, 83.3 % with the straight-path miss, 89.3 %
-- with the miss at the horizon's end, 91.4 % with it where the ball crosses (40 Hz, every throw
-- at 3.000 s); the 60 Hz camera, the throw's instant drawn and the climb start, damped rate steps
-- and floor of the dodge brought it here.

scenario{ name = "front-cone", kind = "sweep", duration = 8, seed = 1, perception = "camera" }

drone{ position = {0, 0, -1.5}, yaw_deg = 0 }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "avoid" }
hover{ offset = {-0.5, 0, 0} }

local speed = random.uniform(4, 14, "speed_mps")
local azimuth = random.uniform(-30, 30, "azimuth_deg")     -- 0: along the optical axis
local elevation = random.uniform(0, 20, "elevation_deg")   -- 0: level with the drone
local reach = 0.9 * speed * speed / 9.81                   -- a low arc's range is at most v²/g
local distance = math.min(random.uniform(3.5, 6.0, "distance_m"), reach)
local hand_up = random.uniform(0.0, 0.3, "hand_height_m")  -- the hand above the line of the throw
local hand_side = random.uniform(-0.15, 0.15, "hand_side_m")
local aim_y = random.normal(0.0, 0.1, "aim_y_m")           -- scatter at the drone (m)
local aim_z = random.normal(0.0, 0.1, "aim_z_m")

local az, el = math.rad(azimuth), math.rad(elevation)
-- World NED: the drone faces +x; up is -z. The side offset is horizontal, across the line of throw.
local function launch_point(p)
  return { p[1] + distance * math.cos(el) * math.cos(az) - hand_side * math.sin(az),
           p[2] + distance * math.cos(el) * math.sin(az) + hand_side * math.cos(az),
           p[3] - distance * math.sin(el) - hand_up }
end

-- The throw's instant, drawn over 0.1 s: a person's throw keeps no time with the camera's frames or
-- the controller's solves, and the dodge depends on that phase (a throw at the very tick where a
-- frame and a solve fall together was measured markedly worse: README, "Tuning and evaluation
-- seeds"). Drawn last, so that the throw's geometry for a seed is what it was.
local throw_time = random.uniform(3.0, 3.1, "throw_time_s")
at(throw_time, function()
  local p = drone.position()
  throw{ from = launch_point(p), at = {p[1], p[2] + aim_y, p[3] + aim_z}, speed = speed, name = "ball" }
end)

expect{ no_collision = true }
expect{ min_altitude = 0.3 }
-- Back under 0.3 m of the hover point within the paper's 4.8 s of the throw, for good.
expect{ recovered = { position_error = 0.3, within = 4.8, after_event = "ball" } }
