type: circle
from_start: &t true
radius: &r 2.0
speed: *r
start_angle: .nan
