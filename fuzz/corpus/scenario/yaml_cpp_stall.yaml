# Paper, Sectien
# removed at the same rate (30-45 s start: 15
  end: 45
 ,ramp: 15         #and down at the same rate
compensation: {on: 0, off: 30}
