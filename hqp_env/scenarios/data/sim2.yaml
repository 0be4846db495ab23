# The paper's Simulation II: six robots in the pentagon of Fig. 9 form the shape (S1), then
# carry the payload to a goal 12 m away with heading -90°, past a round obstacle, a square and
# a square rotated by 45°. Sizes and positions of the obstacles are ours: the straight path
# keeps 2.74 m or more from each, more than the team needs (max(1.5 + 0.8, √2 (1.5 + 0.3)) =
# 2.55 m, the payload plate's reach), and each is within the 3 m sensing range of it. SI
# units, angles in radians.
name: sim2
# Offset points = the shape below, each moved by 0.18-0.27 m, headings off by up to 0.1 rad;
# robot centres 0.2 m (offset_length) behind them.
robots:
  - [1.1641, 0.7657, 0.08]
  - [0.8939, -0.6697, -0.06]
  - [-0.4125, -1.3466, 0.1]
  - [-1.7998, -0.19, -0.05]
  - [-0.613, 1.1626, 0.07]
  - [-0.3992, 0.168, -0.09]
# A regular pentagon of circumradius 1.5 m (vertices at ±36°, ±108°, 180°) and its centre.
shape:
  - [1.213525, 0.881678]
  - [1.213525, -0.881678]
  - [-0.463525, -1.426585]
  - [-1.5, 0.0]
  - [-0.463525, 1.426585]
  - [0.0, 0.0]
heading_weights: [0.5, 0.5, 0.0, 0.0, 0.0, 0.0]   # the two front vertices
goals: [[12.0, 0.0, -1.5707963267948966]]
obstacles:
  - circle: {center: [4.0, 3.25], radius: 0.5}
  - box: {center: [7.5, -3.25], size: [1.0, 1.0]}
  - box: {center: [10.5, 3.45], size: [1.0, 1.0], angle: 0.7853981633974483}
payload_mounted: false
# Obstacle sensing range, set explicitly (the default, the team safety distance + 1 m,
# would be 3.55 m).
sensor_range: 3.0
