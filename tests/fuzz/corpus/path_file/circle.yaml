type: circle
from_start: false
radius: 1.0
speed: -0.3
start_angle: 0.0
