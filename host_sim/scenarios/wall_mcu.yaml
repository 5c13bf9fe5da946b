# The paper's wall test flown by the Cortex-M firmware's profile (mcu_uav: a 64 x 64 x 8 voxel
# window, so the UAV flies planar at its start altitude; a 256-node escape; 24 nodes a step).
# The same world, vehicle and camera as wall.yaml.
name: wall_mcu
vehicle: uav
seed: 1
start: [0, 0, 2.5]
goal: [7, 0, 2.5]
goal_tolerance: 0.3
time_limit: 120
world:
  ground: 0
  primitives:
    - wall: {from: [3.5, -2.5], to: [3.5, 2.5], thickness: 0.3, z: [0, 4]}
sensor: {type: depth_camera, range: 5, rate_hz: 10}  # 320 x 240, 87 x 58 deg, stereo noise, 1 % dropouts
estimate: {noise_std: 0.01, drift_std: 0.01}
planner: {kind: cell_astar, profile: mcu_uav, rate_hz: 10, grid: 0.25, big_step: 1.0, cell_size: 7,
          avoidance_range: 3.0}
uav: {radius: 0.35, max_speed_xy: 1.0}
