# The §7.3 field set up so that the three scoring tasks of §7.3.4 choose differently: as
# configs/field/identification.yaml (a camera that sees the whole field, no obstacle robots), and
# - aim_turn: Aimable2Score holds when a turn of at most 1 rad faces the goal mouth with a clear
#   shot line — the thesis's "one rotation away from being in a good position to score". With the
#   heading-ray rule alone the robot, which catches the ball facing it, is never aimable at the
#   catch, so the switch between aiming now and dribbling on never arises (Aim2Score selected 0
#   times in 300 data collection episodes). 1 rad, not less: after a goal the ball goes back to
#   the midfield and the robot comes round it from the side, catching it up to 0.85 rad off the
#   goal's direction (with 0.5 rad, 1 aimable catch of 52 in 600 s of play).
# - shot_range: GoalOpportunity from up to 10 m from the goal (the midfield included), so that
#   Shoot_First does shoot from where it caught the ball instead of waiting in Aim2Score.
# - kick_angle_noise: 0.1 rad, so that a shot from far misses more often than one from near
#   (standard deviation 0.9 m at 9 m, 0.3 m at 3 m, against a 1 m half mouth).
see_half_angle: 3.15
see_range: 25
aim_turn: 1.0
shot_range: 10
kick_angle_noise: 0.1
