type: waypoints
from_start: false
speed: 0.25
points: [[0, 0], [1.0, 0], [1.0, 1.0], [0, 1.0]]
