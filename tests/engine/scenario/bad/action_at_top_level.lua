-- error: throw{…} acts on the running simulation: call it inside an event
-- line: 3
throw{ from = {5, 0, -1.6}, at = "drone", speed = 7.4 }
