-- exit: 2
-- output: string.find: matching this pattern
-- line: 6
-- One set [...] of ten million characters, scanned at every byte of the subject.
local set = "[" .. string.rep("b", 1e7) .. "]"
string.find(string.rep("a", 1000), set)
