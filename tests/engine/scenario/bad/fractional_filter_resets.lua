-- error: min_filter_resets = 1.5: must be a whole number
-- line: 4
scenario{ name = "half", duration = 2 }
expect{ min_filter_resets = 1.5 }
