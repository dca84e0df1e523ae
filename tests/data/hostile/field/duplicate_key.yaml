length: 9
width: 6
length: 12
