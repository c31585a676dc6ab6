# A slalom through four gates 0.6 m apart, weaving 0.25 m either side of the
# x axis, then back to the axis; it ends facing +x. Driven from the origin
# facing +x (balancebot sim --scenario waypoints --waypoints examples/slalom.yaml).
- [0.6, 0.25]
- [1.2, -0.25]
- [1.8, 0.25]
- [2.4, -0.25]
- {x: 3.0, y: 0.0, heading: 0.0}
