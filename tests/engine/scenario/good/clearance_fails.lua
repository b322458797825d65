-- Runs fine but asks for the impossible: 100 m clearance from targets 2.5 m away. Must fail (exit 1).
scenario{ name = "clearance-fails", duration = 1, perception = "oracle" }
controller{ task = "hover" }
expect{ min_clearance = 100 }
