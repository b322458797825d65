-- error: camera{}: tilt_deg = -30 deg: from 0 (forward) to 90 (straight down)
-- line: 3
camera{ tilt_deg = -30 }
