-- error: controller{}: climb_start needs reference = "rollout"
-- line: 3
controller{ task = "avoid", reference = "hover-point", climb_start = true }
