# cella_node's car run (tests/node): drive from (0, 0) facing east to (10, 0) past a box on the
# straight line that the node learns about only from the UDP scanner points.
name: node_car_box
vehicle: car
seed: 5
start: [0, 0]
start_yaw_deg: 0
goal: [10, 0]
goal_tolerance: 0.5
time_limit: 60
world:
  primitives:
    - box: {center: [5, 0.3, 0.5], size: [1, 1.6, 1]}
sensor: {type: range_scanner, beams: 181, fov_deg: 270, range: 8, rate_hz: 10, noise_std: 0.01,
         dropout: 0.0, mount_height: 0.3}
estimate: {noise_std: 0.0, drift_std: 0.0}
planner: {kind: cell_astar, rate_hz: 20, grid: 0.4, big_step: 0.8, cell_size: 5, avoidance_range: 2.5, map_resolution: 0.1}
car: {radius: 0.3, wheelbase: 0.33, max_steer_deg: 25, max_speed: 1.0, max_accel: 1.0, link: can}
