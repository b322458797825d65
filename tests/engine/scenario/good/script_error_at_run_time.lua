-- Loads fine; the event at t = 0.5 s indexes nil, a script error found only while running (exit 2).
scenario{ name = "runtime-error", duration = 1, perception = "oracle" }
controller{ task = "hover" }
at(0.5, function()
  local nothing = nil
  return nothing.field
end)
