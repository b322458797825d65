-- error: controller{}: horizon = 0: must be a whole number from 1 to 200
-- line: 3
controller{ task = "avoid", horizon = 0 }
