# A flight through a real scan: the Freiburg campus OctoMap (fr_campus.bt, 0.2 m voxels, from
# ../shared/datasets/octomap beside the clone). Occupied leaves are the obstacles; the drone
# only knows what its own depth camera shows it.
name: campus_scan
vehicle: uav
seed: 5
start: [0, -3, 2]
goal: [35, -12, 2]
goal_tolerance: 0.3
time_limit: 300
world:
  octomap: {file: ../../../shared/datasets/octomap/fr_campus.bt}
sensor: {type: depth_camera, range: 5, rate_hz: 10}  # 320 x 240, 87 x 58 deg, stereo noise, 1 % dropouts
estimate: {noise_std: 0.01, drift_std: 0.01}
planner: {kind: cell_astar, rate_hz: 10, grid: 0.25, big_step: 1.0, cell_size: 7, avoidance_range: 3.0}
uav: {radius: 0.35, max_speed_xy: 1.0}
