-- error: controller{}: dive_brake = -6 m/s^2: must not be negative
-- line: 3
controller{ task = "avoid", dive_brake = -6 }
