-- error: within is missing: the time allowed (s), e.g. reached = {position_error = 0.2, within = 3.8}
-- line: 4
hover{ goal = {0, 0, -1} }
expect{ reached = {position_error = 0.2} }
