type: lemniscate
from_start: true
length: 2.0
angular_speed: 0.2617993878
start_phase: 1.5707963268
