-- error: controller{}: dive_limit = -0.5 m: must not be negative
-- line: 3
controller{ task = "avoid", dive_limit = -0.5 }
