# The paper's long-distance flight (docs/cell-astar.md section 6): from (0, 0, 6) past a
# row of trees to the balcony of a building at (45, -6, 8); 45.44 m in a straight line.
# Paper (Gazebo + PX4): 98.7 s mission, 91000 nodes.
name: long_distance
vehicle: uav
seed: 2
start: [0, 0, 6]
goal: [45, -6, 8]
goal_tolerance: 0.3
time_limit: 300
world:
  ground: 0
  primitives:
    # Trees: trunks with a crown, several on or near the straight line.
    - cylinder: {center: [7, -0.9], radius: 0.3, z: [0, 5]}
    - cylinder: {center: [7, -0.9], radius: 1.6, z: [5, 10]}
    - cylinder: {center: [13, -2.5], radius: 0.3, z: [0, 5]}
    - cylinder: {center: [13, -2.5], radius: 1.5, z: [5, 9.5]}
    - cylinder: {center: [17, 1.0], radius: 0.3, z: [0, 6]}
    - cylinder: {center: [17, 1.0], radius: 1.8, z: [6, 11]}
    - cylinder: {center: [21, -2.6], radius: 0.35, z: [0, 5]}
    - cylinder: {center: [21, -2.6], radius: 1.7, z: [5, 10.5]}
    - cylinder: {center: [26, -5.5], radius: 0.3, z: [0, 6]}
    - cylinder: {center: [26, -5.5], radius: 1.6, z: [6, 10]}
    - cylinder: {center: [30, -3.8], radius: 0.3, z: [0, 5.5]}
    - cylinder: {center: [30, -3.8], radius: 1.5, z: [5.5, 10]}
    - cylinder: {center: [35, -4.9], radius: 0.3, z: [0, 5]}
    - cylinder: {center: [35, -4.9], radius: 1.4, z: [5, 9]}
    - cylinder: {center: [10, 4], radius: 0.3, z: [0, 5]}
    - cylinder: {center: [10, 4], radius: 1.5, z: [5, 9]}
    - cylinder: {center: [24, -9], radius: 0.3, z: [0, 5]}
    - cylinder: {center: [24, -9], radius: 1.5, z: [5, 9]}
    # The building: 12 m tall, its facade at x = 47, a balcony slab (floor at 6 m) on it.
    - box: {min: [47, -16, 0], max: [57, 6, 12]}
    - box: {min: [43.5, -8.5, 5.7], max: [47, -3.5, 6.0]}
sensor: {type: depth_camera, range: 5, rate_hz: 10}  # 320 x 240, 87 x 58 deg, stereo noise, 1 % dropouts
estimate: {noise_std: 0.01, drift_std: 0.01}
planner: {kind: cell_astar, rate_hz: 10, grid: 0.25, big_step: 1.0, cell_size: 7, avoidance_range: 3.0, map_resolution: 0.25}
uav: {radius: 0.35, max_speed_xy: 1.0}
