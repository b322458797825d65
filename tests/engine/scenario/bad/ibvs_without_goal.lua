-- error: the IBVS baseline needs 4 targets and a goal view of them
-- line: 3
controller{ task = "hover", law = "ibvs" }
