# Far beyond a half turn: the limit named is aim_turn's own (was "at most 1e6").
aim_turn: 1e308
