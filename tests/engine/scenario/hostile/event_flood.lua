-- exit: 2
-- output: too many events scheduled
-- line: 4
for i = 1, 200000 do every(0.001, function() end) end
