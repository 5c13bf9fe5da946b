# A tall, wide wall with a window above the ground, 2.6 m wide (twice the inflated body: the
# UAV's 0.35 m radius plus the 0.3 m safety margin) and 2.4 m tall (1.3 to 3.7 m), off the
# straight line; the goal lies behind the wall at the flight altitude.
name: window_wall
vehicle: uav
seed: 6
start: [0, 0, 2.5]
goal: [8, 0, 2.5]
goal_tolerance: 0.3
time_limit: 200
world:
  ground: 0
  primitives:
    - wall: {from: [4, -12], to: [4, 0.7], thickness: 0.3, z: [0, 10]}
    - wall: {from: [4, 3.3], to: [4, 12], thickness: 0.3, z: [0, 10]}
    - wall: {from: [4, 0.7], to: [4, 3.3], thickness: 0.3, z: [0, 1.3]}
    - wall: {from: [4, 0.7], to: [4, 3.3], thickness: 0.3, z: [3.7, 10]}
sensor: {type: depth_camera, range: 5, rate_hz: 10}  # 320 x 240, 87 x 58 deg, stereo noise, 1 % dropouts
estimate: {noise_std: 0.01, drift_std: 0.01}
planner: {kind: cell_astar, rate_hz: 10, grid: 0.25, big_step: 1.0, cell_size: 7, avoidance_range: 3.0}
uav: {radius: 0.35, max_speed_xy: 1.0}
