# The paper's Simulation I: four robots carry the payload from formation pose (0, 0, 0) to
# (5, 3, 0), no obstacles. SI units, angles in radians.
name: sim1
# Robot centres = offset points of the 2 m square minus l = 0.2 m (ControllerParams'
# offset_length) along the heading θ = 0.
robots:
  - [0.8, 1.0, 0.0]
  - [0.8, -1.0, 0.0]
  - [-1.2, -1.0, 0.0]
  - [-1.2, 1.0, 0.0]
shape: [[1.0, 1.0], [1.0, -1.0], [-1.0, -1.0], [-1.0, 1.0]]
heading_weights: [0.5, 0.5, 0.0, 0.0]   # the two front robots: the heading points along +x
goals: [[5.0, 3.0, 0.0]]
payload_mounted: true                   # in the shape already: start in S2
# Obstacle sensing range, set explicitly (the default, the team safety distance + 1 m,
# would be 3.42 m).
sensor_range: 3.0
