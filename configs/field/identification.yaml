# The field of the §7.3 identification experiment. The thesis's robots see all around them
# (omnidirectional camera), and §7.3.3 takes SeeBall as always true: the camera here covers the
# whole circle and the whole field. No obstacle robots: our controllers do not steer around
# obstacles, and with the nine of configs/field/chapter7.yaml most runs of the Score_Goal tasks stall
# against one (7 of 10 in a trial with Shoot_Later).
see_half_angle: 3.15
see_range: 25
