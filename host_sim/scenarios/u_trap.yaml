# A U-shaped trap: the open side faces the start, the goal lies behind its closed end, and the
# walls are 12 m tall. tx2_uav's route guidance sees the closed end and leads round the outside;
# without it (planner.route_guidance: false) Cell A* has to notice the dead end and leave it (the
# dead-end escape), then go around.
name: u_trap
vehicle: uav
seed: 3
start: [0, 0, 2.5]
goal: [11, 0, 2.5]
goal_tolerance: 0.3
time_limit: 300
world:
  ground: 0
  primitives:
    - wall: {from: [4, 2.2], to: [7, 2.2], thickness: 0.4, z: [0, 12]}
    - wall: {from: [4, -2.2], to: [7, -2.2], thickness: 0.4, z: [0, 12]}
    - wall: {from: [7, -2.2], to: [7, 2.2], thickness: 0.4, z: [0, 12]}
sensor: {type: depth_camera, range: 5, rate_hz: 10}  # 320 x 240, 87 x 58 deg, stereo noise, 1 % dropouts
estimate: {noise_std: 0.01, drift_std: 0.005}
planner: {kind: cell_astar, rate_hz: 10, grid: 0.25, big_step: 1.0, cell_size: 7, avoidance_range: 3.0}
uav: {radius: 0.35, max_speed_xy: 1.0}
# Arrives: guided round the cup's outside. Without guidance the escape explores frontier by
# frontier (turning to look at each) until a node closer to the goal than the dead end is
# reachable, out through the mouth and round the outside.
