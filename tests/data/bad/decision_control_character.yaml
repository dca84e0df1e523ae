# A decision name with a control byte: quoted with the byte shown as \x01, not raw.
places: {a: 1, b: 0, c: 0}
transitions:
  x: {weight: 1, in: [a], out: [b], decision: "d\x01e"}
  y: {weight: 1, in: [a], out: [c], decision: "d\x01e"}
