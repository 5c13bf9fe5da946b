#!/usr/bin/env python3
"""Plots one cella-sim run folder: top.png (x-y) and side.png (x-z).

Each view shows the world (primitives, grid cells, scan voxels), what the firmware's map
learned (map.csv, occupied voxels), the true trajectory, the estimate the vehicle flew on,
and the start and goal.  Usage: plot_run.py RUN_DIR
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle, Polygon, Rectangle  # noqa: E402


def read_csv(path):
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def box_corners(b):
    (cx, cy, cz), (hx, hy, hz), yaw = b["center"], b["half_size"], b["yaw"]
    c, s = math.cos(yaw), math.sin(yaw)
    pts = []
    for dx, dy in ((-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)):
        pts.append((cx + c * dx - s * dy, cy + s * dx + c * dy))
    return pts, cz - hz, cz + hz


def draw(ax, world, traj, learned, voxels, view):
    """view 'top' plots (x, y); view 'side' plots (x, z)."""
    obstacle = dict(facecolor="0.55", edgecolor="0.3", linewidth=0.5)
    patches = []
    for b in world["boxes"]:
        pts, z0, z1 = box_corners(b)
        if view == "top":
            patches.append(Polygon(pts, closed=True))
        else:
            xs = [p[0] for p in pts]
            patches.append(Rectangle((min(xs), z0), max(xs) - min(xs), z1 - z0))
    for c in world["cylinders"]:
        if view == "top":
            patches.append(Circle((c["x"], c["y"]), c["radius"]))
        else:
            patches.append(Rectangle((c["x"] - c["radius"], c["z_min"]), 2 * c["radius"], c["z_max"] - c["z_min"]))
    grid = world.get("grid")
    if grid:
        cell, height = grid["cell"], grid["height"]
        for x, y in grid["blocked"]:
            if view == "top":
                patches.append(Rectangle((x, y), cell, cell))
            else:
                patches.append(Rectangle((x, 0), cell, height))
    if patches:
        ax.add_collection(PatchCollection(patches, **obstacle, zorder=1))
    if voxels:
        step = max(1, len(voxels) // 60000)
        vs = voxels[::step]
        xs = [float(v["x"]) for v in vs]
        ys = [float(v["y"] if view == "top" else v["z"]) for v in vs]
        ax.scatter(xs, ys, s=1.2, c="0.45", marker="s", linewidths=0, zorder=1, label="scan (truth)")
    if world.get("ground") is not None and view == "side":
        ax.axhline(world["ground"], color="0.3", linewidth=1.0, zorder=1)
    if learned:
        xs = [float(v["x"]) for v in learned]
        ys = [float(v["y"] if view == "top" else v["z"]) for v in learned]
        ax.scatter(xs, ys, s=1.5, c="tab:orange", marker="s", linewidths=0, zorder=2, label="map: occupied")
    if traj:
        k = "y" if view == "top" else "z"
        ax.plot([float(t["est_x"]) for t in traj], [float(t["est_" + k]) for t in traj], "--", color="tab:blue",
                linewidth=0.8, zorder=3, label="estimate")
        ax.plot([float(t["x"]) for t in traj], [float(t[k]) for t in traj], color="tab:red", linewidth=1.5,
                zorder=4, label="flown (truth)" if world["vehicle"] == "uav" else "driven (truth)")
    i = 1 if view == "top" else 2
    ax.plot(world["start"][0], world["start"][i], "o", color="tab:green", markersize=7, zorder=5, label="start")
    ax.plot(world["goal"][0], world["goal"][i], "*", color="gold", markeredgecolor="k", markersize=12, zorder=5,
            label="goal")
    lo, hi = world["view_min"], world["view_max"]
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[i], hi[i])
    ax.set_aspect("equal")
    ax.set_xlabel("x east (m)")
    ax.set_ylabel("y north (m)" if view == "top" else "z up (m)")
    ax.grid(True, linewidth=0.3)


def main():
    run_dir = sys.argv[1]
    with open(os.path.join(run_dir, "world.json")) as f:
        world = json.load(f)
    traj = read_csv(os.path.join(run_dir, "trajectory.csv"))
    learned = read_csv(os.path.join(run_dir, "map.csv"))
    voxels = read_csv(os.path.join(run_dir, "world_voxels.csv"))
    for view in ("top", "side"):
        lo, hi = world["view_min"], world["view_max"]
        i = 1 if view == "top" else 2
        aspect = (hi[i] - lo[i]) / max(hi[0] - lo[0], 1e-6)
        fig, ax = plt.subplots(figsize=(9, max(2.5, min(9, 9 * aspect)) + 1.0))
        draw(ax, world, traj, learned, voxels, view)
        ax.set_title("%s: %s view" % (world["name"], view))
        ax.legend(loc="best", fontsize=7, framealpha=0.8)
        fig.tight_layout()
        fig.savefig(os.path.join(run_dir, view + ".png"), dpi=110)
        plt.close(fig)


if __name__ == "__main__":
    main()
