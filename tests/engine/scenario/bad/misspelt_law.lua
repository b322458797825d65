-- error: controller{}: law = "ibv" (did you mean 'ibvs'?): must be one of impc, ibvs
-- line: 3
controller{ task = "hover", law = "ibv" }
