# cella_node's end-to-end flight (tests/node): hover at (0, 0, 2.5), reach (9, 0, 2.5) past a
# pillar on the straight line that the node learns about only from the UDP depth points.
name: node_pillar
vehicle: uav
seed: 3
start: [0, 0, 2.5]
goal: [9, 0, 2.5]
goal_tolerance: 0.3
time_limit: 60
world:
  ground: 0
  primitives:
    - box: {min: [4.2, -0.8, 0], max: [5.0, 0.6, 5]}
sensor: {type: depth_camera, fov_deg: [87, 58], resolution: [32, 24], range: 6, rate_hz: 10,
         noise_std: 0.005, dropout: 0.0}
estimate: {noise_std: 0.0, drift_std: 0.0}
planner: {kind: cell_astar, rate_hz: 20, grid: 0.3, big_step: 1.0, cell_size: 7, avoidance_range: 3.0, map_resolution: 0.1}
uav: {radius: 0.3, max_speed_xy: 1.5, link: mavlink}
