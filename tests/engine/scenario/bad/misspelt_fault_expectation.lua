-- error: expect{}: unknown key 'max_filter_reset' (did you mean 'max_filter_resets'?)
-- line: 4
scenario{ name = "typo", duration = 2 }
expect{ max_filter_reset = 0 }
