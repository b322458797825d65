-- error: goal z = 1 m is not above the ground: NED has z down, so use z < 0
-- line: 3
hover{ goal = {0, 0, 1} }
