-- exit: 2
-- output: unknown key '[*+?\'
-- line: 4
scenario{
  name = "x",
  ["[*+?\\"] = 2,
}
