# A key without a value, last in the file: named at its own line (was the line after it).
see_range: 25
aim_turn:
