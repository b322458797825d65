-- Every throw the camera can see coming: launched inside the camera's field of view (87° × 56.5°,
-- here ±40° of azimuth and -10° to +25° of elevation, so the ball stays in view as it arcs) and
-- far enough away that it is in view at least 0.3 s before it would hit (3.5–6 m, and at least
-- 0.35 s of flight at its speed), 4–14 m/s, aimed at the drone, with the hand's height and side
-- offsets. Camera perception. Sweep it:
--   rvs sweep scripts/sweeps/in_view.lua --runs 400 --base-seed 1000 -j 2 --out runs/in_view
--   rvs plot runs/in_view
-- A ball too slow to reach from there is thrown from where it can (80 % of the low arc's range).
-- Measured (camera, evaluation seeds 1000-1399, 400 runs, 396 real threats): 60.6 % dodged
--   (Wilson 95 % 55.7-65.3 %), closest approach median 0.040 m; 6-8 m/s 80 % (71-87), 12-14 m/s
--   47 % (35-59); within +-10 deg of the axis 74 % (64-81), 30-40 deg either side 44-56 %;
--   20-25 deg elevation 31 % (21-45). Of the 156 failures 154 are contacts (144 grazes, mesh
--   clearance above -5 mm) and 32 dive below 0.3 m; 43 balls were never measured.
--   `tools/rvs sweep scripts/sweeps/in_view.lua --runs 400 --base-seed 1000 -j 2`

scenario{ name = "in-view", kind = "sweep", duration = 8, seed = 1, perception = "camera" }

drone{ position = {0, 0, -1.5}, yaw_deg = 0 }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "avoid" }
hover{ offset = {-0.5, 0, 0} }

local speed = random.uniform(4, 14, "speed_mps")
local azimuth = random.uniform(-40, 40, "azimuth_deg")
local elevation = random.uniform(-10, 25, "elevation_deg")
local reach = 0.8 * speed * speed / 9.81  -- below the low arc's v²/g: drag, and throws from below
local distance = math.min(math.max(random.uniform(3.5, 6.0, "distance_m"), 0.35 * speed), reach)
local hand_up = random.uniform(0.0, 0.3, "hand_height_m")
local hand_side = random.uniform(-0.15, 0.15, "hand_side_m")

local az, el = math.rad(azimuth), math.rad(elevation)
local function launch_point(p)
  local z = p[3] - distance * math.sin(el) - hand_up
  return { p[1] + distance * math.cos(el) * math.cos(az) - hand_side * math.sin(az),
           p[2] + distance * math.cos(el) * math.sin(az) + hand_side * math.cos(az),
           math.min(z, -0.3) }  -- NED: at least 0.3 m above the ground
end

at(3.0, function()
  throw{ from = launch_point(drone.position()), at = "drone", speed = speed, name = "ball" }
end)

expect{ no_collision = true }
expect{ min_altitude = 0.3 }
