-- exit: 2
-- output: time limit exceeded
-- Many predicates, each well under the instruction budget, that together use Lua time without end.
scenario{ duration = 60 }
for i = 1, 5000 do
  when(function() local x = 0 for k = 1, 300 do x = x + k end return false end, function() end)
end
