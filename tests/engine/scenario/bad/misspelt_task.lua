-- error: controller{}: task = "hovr" (did you mean 'hover'?): must be one of avoid, hover, hover-one
-- line: 3
controller{ task = "hovr" }
