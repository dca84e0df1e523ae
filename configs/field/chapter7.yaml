# The field of the thesis's ch. 7 experiments (Webots there): nine obstacle robots holding their
# positions. The thesis gives no coordinates; these spread them over both halves, clear of the
# centre spot and the goal mouths (reconstruction, see docs/world.md).
obstacles:
  - [-6.0, -3.0]
  - [-6.0, 3.0]
  - [-3.5, 0.0]
  - [-1.5, -4.0]
  - [-1.5, 4.0]
  - [2.0, -2.0]
  - [2.0, 2.5]
  - [5.0, -4.0]
  - [6.5, 1.5]
