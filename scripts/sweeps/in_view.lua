-- Every throw the camera can see coming: a ball that would hit a drone staying put and would lie
-- inside the camera's view (87° × 56.5°, 0.33–6 m) for at least 0.3 s as it closed in. Launched
-- within ±45° of azimuth and -10° to +25° of elevation of the camera's axis, 3.5–6 m away (and at
-- least 0.35 s of flight at its speed), 4–14 m/s, aimed at the drone, with the hand's height and
-- side offsets; each throw is drawn afresh until preview_throw{} says it would hit and be seen for
-- 0.3 s, so the launch inside the view is not enough: a lob that climbs out of the view is redrawn.
-- Camera perception. Sweep it:
--   rvs sweep scripts/sweeps/in_view.lua --runs 400 --base-seed 1000 -j 2 --out runs/in_view
--   rvs plot runs/in_view
-- A ball too slow to reach from there is thrown from where it can (80 % of the low arc's range).
-- The parameters a sweep reports are those of the throw made (the last draw of each name).
-- Measured (camera, evaluation seeds 1000-1399, 400 runs, every one a real threat): 99.3 % dodged
--   (Wilson 95 % 97.8-99.7 %), closest approach median 0.586 m; 4-6 m/s 30/30, 6-8 m/s 88/89
--   (99 %, 94-100), 8-10 m/s 101/102, 10-12 m/s 92/92, 12-14 m/s 86/87 (99 %, 94-100). One failure
--   is a contact (13.7 m/s); two dodge with 0.35-0.39 m to spare but dive to 0.24-0.25 m above
--   the ground (7.9 and 9.3 m/s, -5 and +5 deg of elevation). Every dodge is back under 0.3 m of
--   the hover point within 4.8 s. No throw from 20-25 deg of elevation stays in view for 0.3 s.
--   `tools/rvs sweep scripts/sweeps/in_view.lua --runs 400 --base-seed 1000 -j 2`.

scenario{ name = "in-view", kind = "sweep", duration = 8, seed = 1, perception = "camera" }

drone{ position = {0, 0, -1.5}, yaw_deg = 0 }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "avoid" }
hover{ offset = {-0.5, 0, 0} }

local kSeenFor = 0.3  -- s in view while closing in, for a drone that stays put

-- One throw from the drone at p: the launch point and the speed.
local function draw_throw(p)
  local speed = random.uniform(4, 14, "speed_mps")
  local az = math.rad(random.uniform(-45, 45, "azimuth_deg"))
  local el = math.rad(random.uniform(-10, 25, "elevation_deg"))
  local reach = 0.8 * speed * speed / 9.81  -- below the low arc's v²/g: drag, and throws from below
  local distance = math.min(math.max(random.uniform(3.5, 6.0, "distance_m"), 0.35 * speed), reach)
  local hand_up = random.uniform(0.0, 0.3, "hand_height_m")
  local hand_side = random.uniform(-0.15, 0.15, "hand_side_m")
  local z = p[3] - distance * math.sin(el) - hand_up
  local from = { p[1] + distance * math.cos(el) * math.cos(az) - hand_side * math.sin(az),
                 p[2] + distance * math.cos(el) * math.sin(az) + hand_side * math.cos(az),
                 math.min(z, -0.3) }  -- NED: at least 0.3 m above the ground
  return from, speed
end

local kDraws = 30  -- a throw in view is about half of those drawn: all 30 miss once in 10^9 runs
-- The throw's instant, drawn over 0.1 s: a person's throw keeps no time with the camera's frames or
-- the controller's solves, and the dodge depends on that phase (a throw at the very tick where a
-- frame and a solve fall together was measured markedly worse: README, "Tuning and evaluation
-- seeds").
local throw_time = random.uniform(3.0, 3.1, "throw_time_s")
at(throw_time, function()
  for _ = 1, kDraws do
    local from, speed = draw_throw(drone.position())
    local preview = preview_throw{ from = from, at = "drone", speed = speed }
    if preview.hits and preview.in_view >= kSeenFor then
      throw{ from = from, at = "drone", speed = speed, name = "ball" }
      return
    end
  end
  error("no throw in " .. kDraws .. " draws would hit and be in view for " .. kSeenFor .. " s")
end)

expect{ no_collision = true }
expect{ min_altitude = 0.3 }
-- Back under 0.3 m of the hover point within the paper's 4.8 s of the throw, for good.
expect{ recovered = { position_error = 0.3, within = 4.8, after_event = "ball" } }
