{type: line, from_start: yes, speed: 5.0}
