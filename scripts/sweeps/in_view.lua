-- Every throw the camera can see coming: launched inside the camera's field of view (87° × 56.5°,
-- here ±40° of azimuth and -10° to +25° of elevation, so the ball stays in view as it arcs) and
-- far enough away that it is in view at least 0.3 s before it would hit (3.5–6 m, and at least
-- 0.35 s of flight at its speed), 4–14 m/s, aimed at the drone, with the hand's height and side
-- offsets. Camera perception. Sweep it:
--   rvs sweep scripts/sweeps/in_view.lua --runs 400 --base-seed 1000 -j 2 --out runs/in_view
--   rvs plot runs/in_view
-- A ball too slow to reach from there is thrown from where it can (80 % of the low arc's range).
-- Measured (camera, evaluation seeds 1000-1399, 400 runs, 396 real threats): 83.3 % dodged
--   (Wilson 95 % 79.3-86.7 %), closest approach median 0.200 m; 6-8 m/s 90 % (81-94), 4-6 m/s
--   69 % (58-77), 12-14 m/s 74 % (63-83); within +-10 deg of the axis 94 % (87-97), 30-40 deg left
--   67 % (53-80), right 84 % (71-92); 20-25 deg elevation 46 % (34-59). Every dodge is back under
--   0.3 m of the hover point within 4.8 s. All 66 failures are contacts and 2 dive below 0.3 m; 30
--   balls were never measured (every one hit), 19 of them among the 86 slow (4-6 m/s) throws, 9 of
--   the 43 from 30-40 deg left, 24 of the 54 above 20 deg. None of the 30 was in the view for 0.3 s
--   of its approach (29 under 0.05 s): launched at the view's edge, a lob climbs out of it. Over
--   the other 366 threats: 90.2 % (86.7-92.8 %). The in-view condition holds at the launch only:
--   243 of the 396 would have been in view of a drone that stayed put for 0.3 s as they closed in
--   (summary.json threats.in_view_for_0_3_s), and of those 94.2 % were dodged (90.6-96.5 %).
--   `tools/rvs sweep scripts/sweeps/in_view.lua --runs 400 --base-seed 1000 -j 2`.
-- The controller's history on these seeds (README): 60.6 % before the 30 ms actuation delay,
-- 65.6 % before the predicted miss, 66.1 % with the straight-path miss, the 16 m/s² thrust bound
-- and the avoidance iMPC flying the approach to the goal, 81.8 % with the miss measured at the
-- horizon's end.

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
-- Back under 0.3 m of the hover point within the paper's 4.8 s of the throw, for good.
expect{ recovered = { position_error = 0.3, within = 4.8, after_event = "ball" } }
