motor_faults: [{motor: , dk: 0.3, start: 12, end: 25}]
