-- error: controller{}: tilt_limit = 4 rad: must be from 0 to 3.14159
-- line: 3
controller{ task = "avoid", tilt_limit = 4 }
