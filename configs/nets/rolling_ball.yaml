# A free rolling ball (thesis §3.2, Fig. 3.2) seen by a robot with an observation delay
# (§3.2.1, Fig. 3.5). The figure is missing from the text; reconstructed from its description:
# the ball goes from moving fast to moving slowly to stopped, at rate 1/10 per step (the rate
# §6.1.1.2 uses for environment models), and the robot notices that the ball stopped after an
# exponential delay of mean 1 s.
format: tasknet-net/1
name: rolling_ball
places:
  p.BallMovingFast: 1
  p.NOT_BallMovingFast: 0
  p.BallMovingSlow: 0
  p.NOT_BallMovingSlow: 1
  p.BallStopped: 0
  p.NOT_BallStopped: 1
  p.R1BallStopped: 0
  p.NOT_R1BallStopped: 1
transitions:
  slow_down: {rate: 0.1, in: [p.BallMovingFast, p.NOT_BallMovingSlow], out: [p.NOT_BallMovingFast, p.BallMovingSlow]}
  stop: {rate: 0.1, in: [p.BallMovingSlow, p.NOT_BallStopped], out: [p.NOT_BallMovingSlow, p.BallStopped]}
  notice_stop: {rate: 1.0, in: [p.NOT_R1BallStopped], test: [p.BallStopped], out: [p.R1BallStopped]}
