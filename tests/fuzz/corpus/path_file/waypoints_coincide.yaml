type: waypoints
from_start: true
speed: 0.2
points: [[1, 1], [1, 1]]
