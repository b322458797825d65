-- error: controller{}: dive_weight = -1: must not be negative
-- line: 3
controller{ task = "avoid", dive_weight = -1 }
