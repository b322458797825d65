-- error: commands_bounded = false checks nothing; leave it out, or write commands_bounded = true
-- line: 4
scenario{ name = "nothing", duration = 2 }
expect{ commands_bounded = false }
