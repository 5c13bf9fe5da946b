# host_sim: worlds, simulated sensors and vehicles, baselines, benchmarks, reports.
# Host only; may use the heap and host libraries.
