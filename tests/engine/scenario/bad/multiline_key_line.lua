-- error: controller{}: R input weights must be positive
-- line: 7
controller{
  task = "avoid",
  horizon = 15,
  Q = {80, 30, 30, 30, 5, 5, 10, 10, 40, 15},
  R = {0.6, 0.6, 0, 0.1},
}
