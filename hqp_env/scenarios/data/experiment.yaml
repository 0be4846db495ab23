# The paper's experiment: four Huskies in a 2 m square with a 20 kg payload start near
# (2.5, -2.0, 0°), form the square (S1), carry the payload to (12, -4, 90°) and back, past two
# obstacles, with lidar localisation noise of 0.034 m. Obstacle sizes and positions are ours:
# the straight path keeps 2.6 m from each, more than the team needs (max(1.41 + 0.8,
# √2 (1.41 + 0.3)) = 2.42 m, the payload plate's reach), and each is within the 3 m sensing
# range of it. SI units, angles in radians.
name: experiment
# Offset points = the square at (2.5, -2.0) with each corner moved by about 0.1 m, headings
# off by up to 0.06 rad; robot centres 0.2 m (offset_length) behind them.
robots:
  - [3.3802, -1.06, 0.05]
  - [3.2402, -2.902, -0.04]
  - [1.4004, -2.972, 0.06]
  - [1.2302, -1.07, -0.05]
shape: [[1.0, 1.0], [1.0, -1.0], [-1.0, -1.0], [-1.0, 1.0]]
heading_weights: [0.5, 0.5, 0.0, 0.0]
goals:
  - [12.0, -4.0, 1.5707963267948966]   # there, heading 90°
  - [2.5, -2.0, 0.0]                   # and back
obstacles:
  - circle: {center: [6.9, 0.1], radius: 0.4}
  - circle: {center: [8.5, -6.3], radius: 0.4}
payload: {mass: 20.0}
noise: {position_std: 0.034, heading_std: 0.0}
# With 0.034 m noise on every position, the observed ||d - d*|| of a perfect square has median
# 0.11 m and 99.99th percentile 0.27 m, so the paper's 0.02 m switch to S2 would never happen
# and 0.1 m would throw the team back to S1 at random. Ours: switch at 0.15 m (reached within
# a few steps once formed), back to S1 above 0.35 m (noise alone does not get there).
controller: {carry_threshold: 0.15, reform_threshold: 0.35}
payload_mounted: false
# Obstacle sensing range, set explicitly (the default, the team safety distance + 1 m,
# would be 3.42 m).
sensor_range: 3.0
