# The paper's car runs (docs/cell-astar.md section 6, first table): an RC car with a 2-D range
# scanner drives from (0, 0) to the goal (6, 60) through an obstacle field.
# Paper (MATLAB, Cell A*): mission time 40.5-46.3 s, path 80.0-91.9 m over the three goals.
name: car_goal_6_60
vehicle: car
seed: 4
start: [0, 0]
start_yaw_deg: 90
goal: [6, 60]
goal_tolerance: 0.5
time_limit: 240
world:
  primitives:
    - box: {center: [-1, 12, 0.5], size: [4, 1.5, 1]}
    - box: {center: [5, 18, 0.5], size: [3, 3, 1], yaw_deg: 20}
    - cylinder: {center: [1.5, 25], radius: 1.0, z: [0, 1]}
    - box: {center: [10, 28, 0.5], size: [6, 1.5, 1]}
    - cylinder: {center: [-2, 34], radius: 1.2, z: [0, 1]}
    - box: {center: [6, 38, 0.5], size: [2, 5, 1], yaw_deg: -15}
    - cylinder: {center: [16, 36], radius: 1.5, z: [0, 1]}
    - box: {center: [22, 30, 0.5], size: [3, 3, 1]}
    - cylinder: {center: [26, 38], radius: 1.0, z: [0, 1]}
    - box: {center: [12, 45, 0.5], size: [5, 1.5, 1], yaw_deg: 10}
    - cylinder: {center: [3, 48], radius: 1.3, z: [0, 1]}
    - box: {center: [8, 54, 0.5], size: [2, 3, 1]}
    - cylinder: {center: [20, 46], radius: 1.0, z: [0, 1]}
    - box: {center: [14, 20, 0.5], size: [2, 2, 1]}
sensor: {type: range_scanner, beams: 181, fov_deg: 270, range: 10, rate_hz: 10, noise_std: 0.02,
         dropout: 0.01, mount_height: 0.3}
estimate: {noise_std: 0.02, drift_std: 0.01}
planner: {kind: cell_astar, rate_hz: 10, grid: 0.5, big_step: 1.0, cell_size: 5, avoidance_range: 4.0}
car: {radius: 0.4, wheelbase: 0.5, max_steer_deg: 30, max_steer_rate_deg: 120, max_accel: 1.5, max_speed: 2.0}
