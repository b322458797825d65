-- exit: 2
-- output: exceeded
-- Reading an unknown name in a loop: the did-you-mean suggestion is remembered, the loop ends on
-- a limit.
while true do pcall(function() return scenari end) end
