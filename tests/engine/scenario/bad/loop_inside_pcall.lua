-- error: instruction budget exceeded
-- line: 3
while true do pcall(function() while true do end end) end
