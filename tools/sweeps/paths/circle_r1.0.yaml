# A circle of radius 1.0 m at 0.2 m/s, counter-clockwise, placed at the robot.
type: circle
from_start: true
radius: 1.0
speed: 0.2
start_angle: 0
