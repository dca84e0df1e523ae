see_range: -1
