resolution: 2048
channels:
  0: {min: 342, center: 1024, max: 1706}
  1: {min: 338.5, center: 1023.25, max: 1710}
  2: {min: 350, center: 1020, max: 1700, reverse: true}
map: {throttle: 2, turn: 1, arm: 4, mode: 5, aux1: 0, aux2: -1}
