# The paper's lemniscate (the default path of models/go1/quadctl.yaml): 2 m tip to tip, 15 deg/s.
type: lemniscate
from_start: true
length: 2.0
angular_speed: 0.2617993878
start_phase: 1.5707963268
