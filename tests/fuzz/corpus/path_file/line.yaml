type: line
from_start: true
speed: 0.2
