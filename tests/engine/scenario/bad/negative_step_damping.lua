-- error: controller{}: step_damping = a damping below 0: each of the four must be non-negative
-- line: 3
controller{ task = "avoid", step_damping = {100, 100, -1, 0} }
