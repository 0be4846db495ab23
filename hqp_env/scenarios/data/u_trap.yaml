# A local-minimum trap (the paper's conclusion): a U-shaped obstacle lies across the straight
# path with its opening towards the team and the goal behind it. The opening (5.2 m inside)
# is wide enough for the team (2 * (1.41 m + 0.8 m) = 4.43 m), so a purely reactive controller
# drives in and stops at the base; a planner's waypoints are needed. SI units, radians.
name: u_trap
robots:
  - [0.8, 1.0, 0.0]
  - [0.8, -1.0, 0.0]
  - [-1.2, -1.0, 0.0]
  - [-1.2, 1.0, 0.0]
shape: [[1.0, 1.0], [1.0, -1.0], [-1.0, -1.0], [-1.0, 1.0]]
heading_weights: [0.5, 0.5, 0.0, 0.0]
goals: [[12.0, 0.0, 0.0]]
obstacles:
  # Spans x in [4.5, 7.5], y in [-3, 3]; angle π turns the opening towards -x.
  - u_shape: {center: [6.0, 0.0], width: 6.0, depth: 3.0, thickness: 0.4, angle: 3.141592653589793}
payload_mounted: true
# Obstacle sensing range, set explicitly (the default, the team safety distance + 1 m,
# would be 3.42 m).
sensor_range: 3.0
