length: 9
? [width]
: 6
