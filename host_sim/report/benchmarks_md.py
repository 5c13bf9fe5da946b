#!/usr/bin/env python3
"""benchmarks_md.py: write BENCHMARKS.md whole from one make-bench run (python3, standard library).

usage: benchmarks_md.py --results out/bench/results.json --out BENCHMARKS.md
                        [--logs DIR] [--load "LOADAVG"] [--seconds S] [--command TEXT]
                        [--benches bench_a,bench_b] [--repo DIR] [--date "YYYY-MM-DD HH:MM UTC"]

The file is: a header (commit and whether the tree was dirty, date, machine, load at the start of
the run, the benchmarks that ran), the fixed methods text (benchmarks_methods.md beside this
script), one table per key of results.json (every key: a key this script does not know gets a
generic table), then the goals table, met / missed / not run (the Moving AI ones per sensor
radius), judged from the same figures, with what limits each missed goal (LIMITS), and the
benchmarks' own "goal missed:" lines from DIR/bench_*.log. Exit 0 written, 1 unreadable
input, 2 bad command line. The output depends only on its inputs (sorted, no clock readings
besides --date), so two runs differ only in their figures, commit, date, machine and load.
"""
import argparse
import glob
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))

# The goals the benchmarks check and print as "goal missed:" (their constants: bench_plan_step
# kStepP99GoalUs, bench_targets kRamGoal/kFlashGoal/kStepGoal, bench_monte_carlo kSuccessGoal /
# kCollisionsGoal, bench_movingai kSuccessGoals / kLengthRatioGoal / kStepRatioGoal /
# kOracleMismatchGoal / kSensorRadii). tests/readme/test-benchmarks-md checks these values against those sources.
PLAN_STEP_P99_US = 20.0
TARGET_RAM_BYTES = 128 * 1024
TARGET_FLASH_BYTES = 256 * 1024
TARGET_STEP_INSTRUCTIONS = 50000
MC_SUCCESS = 0.995
MC_COLLISIONS = 0
MC_SCAN_SUCCESS = 0.95  # bench_monte_carlo kScanSuccessGoal (collisions: kCollisionsGoal)
MOVINGAI_SUCCESS = {"random": 0.99, "street": 0.99, "dao": 0.97, "rooms": 0.97, "mazes": 0.97, "warframe3d": 1.0}
MOVINGAI_LENGTH_RATIO = 1.15
MOVINGAI_STEP_RATIO = 10.0
MOVINGAI_SENSOR_RADII = (5.0, 10.0)  # cells: bench_movingai's default; the Moving AI goals are judged per radius
ORACLE_MISMATCHES = 0
MAP_UPDATE_MS = 1.0       # cella's TX2 window, one 320 x 240 frame, median thread CPU time
MAP_UPDATE_SPEEDUP = 25.0  # against OctoMap's insertPointCloud with discretize, same process

# Which benchmark writes which key of results.json, in the order of the file.
SECTIONS = [
    ("plan_step", "bench_plan_step", "Planning step (host, thread CPU time per navigator update)"),
    ("map_update", "bench_map_update", "Map update (TX2 window against OctoMap)"),
    ("scheduler", "bench_scheduler", "Scheduler jitter (POSIX clock, 400 Hz)"),
    ("targets", "bench_targets", "Targets: Cortex-M firmware budgets"),
    ("faults", "bench_faults", "Faults (checked at the wire)"),
    ("monte_carlo", "bench_monte_carlo", "Monte Carlo worlds"),
    ("monte_carlo_scans", "bench_monte_carlo_scans", "Monte Carlo over the scans (OctoMap)"),
    ("raycast", "bench_raycast", "World ray caster (simulator)"),
    ("astar_oracle", "bench_movingai", "A* oracle (Moving AI)"),
    ("online", "bench_movingai", "Online navigation (Moving AI)"),
    ("paper_tables", "bench_movingai", "Paper tables"),
]
ONLINE_FIRST = ["suite", "sensor_radius", "planner", "profile", "problems", "reachable", "successes",
                "success_rate", "length_ratio_mean", "length_ratio_median", "length_ratio_all_mean",
                "step_budget_factor", "step_us_p50", "step_us_p99", "step_us_max", "nodes_per_step",
                "memory_bytes", "revisits_mean"]


def num(v):
    """A figure as the tables print it: integers as they are, floats to 4 significant digits."""
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if v == int(v) and abs(v) < 1e15:
            return str(int(v))
        return "%.0f" % v if abs(v) >= 1000 else ("%.1f" % v if abs(v) >= 100 else "%.4g" % v)
    if v is None:
        return "-"
    if isinstance(v, list):
        return ", ".join(num(x) for x in v) if v else "-"
    if isinstance(v, dict):
        return "; ".join("%s %s" % (k, num(v[k])) for k in sorted(v))
    return str(v).replace("|", "\\|").replace("\n", " ")


def flatten(d, prefix=""):
    out = {}
    for k in sorted(d):
        v = d[k]
        if isinstance(v, dict):
            out.update(flatten(v, prefix + k + "."))
        else:
            out[prefix + k] = v
    return out


def table(rows, columns):
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for r in rows:
        lines.append("| " + " | ".join(num(r.get(c)) for c in columns) + " |")
    return "\n".join(lines)


def kv_table(d):
    f = flatten(d)
    return table([{"figure": "`%s`" % k, "value": f[k]} for k in f], ["figure", "value"])


def columns_of(rows, first=()):
    keys = []
    for r in rows:
        for k in r:
            if k not in keys:
                keys.append(k)
    return [k for k in first if k in keys] + sorted(k for k in keys if k not in first)


def list_table(rows, first=()):
    flat = [flatten(r) for r in rows]
    return table(flat, columns_of(flat, first))


def render_scan_monte_carlo(value):
    """monte_carlo_scans: one row per scan and the total, then the failed flights and the replay."""
    first = ["scan", "indoor", "flights", "arrived", "success_rate", "collisions", "min_clearance_m",
             "min_clearance_flight", "mean_path_ratio", "failures.collision", "failures.gave_up",
             "failures.timeout", "failures.refused", "unreachable_drawn", "wall_time_s", "realtime_factor"]
    scans = value.get("scans") if isinstance(value.get("scans"), dict) else {}
    rows = [dict(flatten(scans[n]), scan="`%s`" % n) for n in sorted(scans) if isinstance(scans[n], dict)]
    total = {k: v for k, v in value.items() if k not in ("scans", "failed_flights", "replay", "profile")}
    rows.append(dict(flatten(total), scan="**all** (%s)" % value.get("profile", "?")))
    out = table(rows, columns_of(rows, first))
    failed = value.get("failed_flights") or []
    out += "\n\nFailed flights (scan, seed, class): %s." % (", ".join(failed) if failed else "none")
    if value.get("replay"):
        out += " Replay one: `%s`." % value["replay"]
    return out


def scan_monte_carlo_goals(results):
    """The scan flights' goals as (goal, measured, verdict) rows."""
    r = results.get("monte_carlo_scans")
    r = r if isinstance(r, dict) else None
    rate, c = (r.get("success_rate"), r.get("collisions")) if r else (None, None)
    verdict = lambda ok: "not run" if ok is None else ("met" if ok else "**missed**")  # noqa: E731
    return [("Monte Carlo scans success >= %g" % MC_SCAN_SUCCESS,
             "-" if rate is None else "%s (%s of %s flights)" % (num(rate), num(r.get("arrived")), num(r.get("flights"))),
             verdict(None if rate is None else rate >= MC_SCAN_SUCCESS)),
            ("Monte Carlo scans collisions <= %d" % MC_COLLISIONS, "-" if c is None else num(c),
             verdict(None if c is None else c <= MC_COLLISIONS))]


def render(key, value):
    """One key of results.json as markdown."""
    if key == "monte_carlo_scans" and isinstance(value, dict):
        return render_scan_monte_carlo(value)
    if key == "plan_step" and isinstance(value, dict):
        kinds = [k for k in sorted(value) if isinstance(value[k], dict)]
        rows = [dict(value[k], step_kind="`%s`" % k) for k in kinds]
        rest = {k: value[k] for k in value if k not in kinds}
        first = ["step_kind", "us_p50", "us_p99", "us_max", "us_p50_replay_min", "us_p99_replay_min"]
        return list_table(rows, first) + "\n\n" + kv_table(rest)
    if key == "monte_carlo" and isinstance(value, dict):
        rows = [dict(value[v], vehicle=v) for v in sorted(value) if isinstance(value[v], dict)]
        return list_table(rows, ["vehicle", "profile", "worlds", "success_rate", "arrived", "collisions"])
    if key == "raycast" and isinstance(value, dict):
        rows = [dict(value[w], world=w) for w in sorted(value) if isinstance(value[w], dict)]
        return list_table(rows, ["world", "rays", "differ", "frame_rays_per_s", "indexed_rays_per_s",
                                 "reference_rays_per_s", "speedup"])
    if key == "online" and isinstance(value, list):
        return list_table(value, ONLINE_FIRST)
    if key == "paper_tables" and isinstance(value, dict):
        parts = []
        for name in sorted(value):
            parts.append("#### `%s`\n\n" % name + (list_table(value[name], ["planner", "run", "goal"])
                                                   if isinstance(value[name], list) else kv_table(value[name])))
        return "\n\n".join(parts)
    if isinstance(value, dict):
        return kv_table(value)
    if isinstance(value, list) and all(isinstance(r, dict) for r in value):
        return list_table(value, ["fault", "name"])
    return num(value)


# What limits each goal a run misses, by the start of its name (the goals table's last column).
LIMITS = [
    ("plan_step avoid_3d", "This step runs no route guidance: it is Cell A*'s layered cell (`nodes_*` above) on "
                           "this shared 2-core machine, and its p99 follows the load: back-to-back runs of "
                           "`bench_plan_step --only avoid_3d` alone spread by a factor of 4 or more."),
    ("plan_step car_2d", "The route guidance's repairs: in a period where the map cut the route it runs up to "
                         "128 D* Lite expansions (`guidance_expansions_*` above) beside the car's Cell A* step, "
                         "and the car's flight through its block field repairs in about one period in ten "
                         "(`guidance_searches` over `steps`), so those periods make its p99."),
    ("plan_step", "The route guidance's period: up to 64 map `around` queries refreshing the cells near "
                  "the vehicle (`guidance_map_queries_*` above) and, when the map cut the route, up to 512 "
                  "D* Lite expansions; the fast flight repairs rarely (`guidance_searches`), so its p99 "
                  "follows this shared machine's load."),
    ("Moving AI", {"success": "The failures (their kinds in the measured column) are listed in "
                              "`bench_movingai.log`; the route guidance's window is 1024 x 1024 cells, and a "
                              "detour beyond it is taken as straight past its border.",
                   "walked/optimal": "The vehicle sees only the cells within its sensor radius and takes the "
                                     "unknown as free, as D* Lite does, which walks 1.1 to 2.6 times the optimal "
                                     "length on the same problems (the online table): a dead end seen late is "
                                     "walked into and out of, and a long detour weighs fully in the mean. "
                                     "The route guidance also learns the map late: it reads it through at "
                                     "most 64 map queries per period (`plan_step`'s "
                                     "`guidance_map_queries_*`), up to 6 per cell and level, so one sweep "
                                     "of the cells near the vehicle takes several periods and a wall in "
                                     "sight enters the route that much later.",
                   "D* Lite": "Cell A*'s step p99 is the route guidance's repair: on these maps the guidance "
                              "is D* Lite itself at one cell per map cell (its 1024 x 1024 window holds the "
                              "whole map), up to 512 expansions in a period where the map cut the route, while "
                              "the step's p50 stays a few microseconds; a smaller budget trades against the "
                              "success above (256 expansions: random 93.3 % and mazes 80 % at radius 10)."}),
]


def limit_of(goal):
    """What limits a missed goal (prose from LIMITS), or a pointer to the benchmark's log."""
    for prefix, text in LIMITS:
        if goal.startswith(prefix):
            if isinstance(text, str):
                return text
            for key, t in text.items():
                if key in goal:
                    return t
    return "not analysed here: see the benchmark's log"


def failure_kinds(o):
    """An online object's successes and failures by kind, as the success goal's measured column."""
    kinds = [(o.get(k), one, many) for k, one, many in (
        ("timeouts", "timeout", "timeouts"), ("oscillations", "oscillation", "oscillations"),
        ("stalls", "stall", "stalls"), ("collisions", "collision", "collisions"),
        ("false_no_path", "false no-path claim", "false no-path claims"))]
    failed = ", ".join("%d %s" % (n, one if n == 1 else many) for n, one, many in kinds if isinstance(n, int) and n > 0)
    return "%s of %s reachable%s" % (num(o.get("successes")), num(o.get("reachable")),
                                     "; failed: " + failed if failed else "")


def goals(results):
    """[(goal, measured, verdict)] with verdict 'met', 'missed' or 'not run'."""
    out = []

    def add(goal, ok, measured):
        out.append((goal, measured, "not run" if ok is None else ("met" if ok else "**missed**")))

    ps = results.get("plan_step")
    for kind in ("fast_3d", "avoid_3d", "car_2d"):
        s = ps.get(kind) if isinstance(ps, dict) else None
        p99 = s.get("us_p99") if isinstance(s, dict) else None
        add("plan_step %s p99 <= %g us" % (kind, PLAN_STEP_P99_US),
            None if p99 is None else p99 <= PLAN_STEP_P99_US, "-" if p99 is None else "%s us" % num(p99))
    if isinstance(ps, dict):
        add("plan_step flights all arrive", bool(ps.get("all_arrived")), num(ps.get("all_arrived")))
    else:
        add("plan_step flights all arrive", None, "-")

    mu = results.get("map_update")
    mu = mu if isinstance(mu, dict) else None
    ms = mu.get("cella_ms_p50") if mu else None
    add("map_update frame <= %g ms (median)" % MAP_UPDATE_MS, None if ms is None else ms <= MAP_UPDATE_MS,
        "-" if ms is None else "%s ms" % num(ms))
    x = mu.get("speedup_vs_octomap_discretize") if mu else None
    add("map_update >= %gx OctoMap (discretize)" % MAP_UPDATE_SPEEDUP, None if x is None else x >= MAP_UPDATE_SPEEDUP,
        "-" if x is None else "%sx" % num(x))

    t = results.get("targets")
    t = t if isinstance(t, dict) else None
    for goal, field, limit, unit in (("M4 RAM (data + bss + stack)", "ram_bytes", TARGET_RAM_BYTES, "B"),
                                     ("M4 flash (text + data)", "flash_bytes", TARGET_FLASH_BYTES, "B"),
                                     ("M4 worst planning step", "instructions_per_step_max",
                                      TARGET_STEP_INSTRUCTIONS, "instructions")):
        v = t.get(field) if t else None
        add("%s <= %d %s" % (goal, limit, unit), None if v is None else v <= limit,
            "-" if v is None else "%s %s" % (num(v), unit))
    add("M4 wall flight arrives", None if t is None else bool(t.get("arrived")),
        "-" if t is None else num(t.get("arrived")))

    mc = results.get("monte_carlo")
    for vehicle in ("uav", "car"):
        r = mc.get(vehicle) if isinstance(mc, dict) else None
        r = r if isinstance(r, dict) else None
        rate = r.get("success_rate") if r else None
        add("Monte Carlo %s success >= %g" % (vehicle, MC_SUCCESS), None if rate is None else rate >= MC_SUCCESS,
            "-" if rate is None else "%s (%s of %s worlds)" % (num(rate), num(r.get("arrived")), num(r.get("worlds"))))
        c = r.get("collisions") if r else None
        add("Monte Carlo %s collisions <= %d" % (vehicle, MC_COLLISIONS), None if c is None else c <= MC_COLLISIONS,
            "-" if c is None else num(c))

    out += scan_monte_carlo_goals(results)

    online = results.get("online") if isinstance(results.get("online"), list) else []

    def find(suite, planner, radius):
        for o in online:
            if o.get("suite") == suite and o.get("planner") == planner and o.get("sensor_radius") == radius:
                return o
        return None

    # Every radius run, and the default ones whether run or not (an object without a radius is not judged).
    radii = sorted({o["sensor_radius"] for o in online if isinstance(o.get("sensor_radius"), (int, float))}
                   | set(MOVINGAI_SENSOR_RADII))
    suites = sorted({o.get("suite") for o in online if o.get("planner") == "cell_astar"} | set(MOVINGAI_SUCCESS))
    for suite in suites:
        for radius in radii:
            name = "Moving AI %s (sensor radius %s)" % (suite, num(radius))
            c = find(suite, "cell_astar", radius)
            if suite in MOVINGAI_SUCCESS:
                rate = c.get("success_rate") if c else None
                add("%s: Cell A* success >= %g %%" % (name, 100 * MOVINGAI_SUCCESS[suite]),
                    None if rate is None else rate >= MOVINGAI_SUCCESS[suite],
                    "-" if rate is None else "%.1f %% (%s)" % (100 * rate, failure_kinds(c)))
            ratio = c.get("length_ratio_mean") if c else None
            everything = c.get("length_ratio_all_mean") if c else None
            add("%s: Cell A* walked/optimal mean <= %g" % (name, MOVINGAI_LENGTH_RATIO),
                None if ratio is None else ratio <= MOVINGAI_LENGTH_RATIO,
                "-" if ratio is None else "%s (all problems, a failure at its budget: %s)" % (num(ratio), num(everything)))
            d = find(suite, "dstar_lite", radius)
            goal = "%s: D* Lite step p99 / Cell A* step p99 >= %gx" % (name, MOVINGAI_STEP_RATIO)
            if c and d:
                r = d["step_us_p99"] / c["step_us_p99"] if c.get("step_us_p99") else 0.0
                add(goal, r >= MOVINGAI_STEP_RATIO,
                    "%.1fx (%s / %s us)" % (r, num(d["step_us_p99"]), num(c["step_us_p99"])))
            else:
                add(goal, None, "-")
    o = results.get("astar_oracle")
    ran = isinstance(o, dict) and not o.get("skipped")
    add("A* oracle mismatches <= %d" % ORACLE_MISMATCHES, o["mismatches"] <= ORACLE_MISMATCHES if ran else None,
        "%s of %s problems" % (num(o["mismatches"]), num(o["problems"])) if ran else "-")
    return out


def git(repo, *args):
    try:
        return subprocess.run(["git", "-C", repo] + list(args), capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ""


def machine():
    model = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return "%s, %d cores" % (model, os.cpu_count() or 0)


def generate(results, a, missed_lines):
    repo = a.repo
    commit = git(repo, "rev-parse", "--short", "HEAD") or "unknown"
    dirty = git(repo, "status", "--porcelain", "--untracked-files=no")
    ran = a.benches.split(",") if a.benches else sorted({b for k, b, _ in SECTIONS if k in results})
    every = sorted({b for _, b, _ in SECTIONS})
    not_ran = [b for b in every if b not in ran]
    with open(os.path.join(HERE, "benchmarks_methods.md")) as f:
        methods = f.read().strip()
    out = ["# Benchmarks", "",
           "<!-- Generated by host_sim/report/benchmarks_md.py from out/bench/results.json: run `make bench`"
           " instead of editing. -->", "",
           "| run | |", "|---|---|",
           "| commit | `%s`%s |" % (commit, " (uncommitted changes in the tree)" if dirty else ""),
           "| date | %s |" % (a.date or time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())),
           "| machine | %s |" % machine(),
           "| load at the start (/proc/loadavg) | %s |" % (a.load or "not recorded"),
           "| command | %s |" % (a.command or "`make bench`"),
           "| benchmark time | %s |" % (("%s s" % a.seconds) if a.seconds else "not recorded"),
           "| benchmarks run | %s |" % (", ".join("`%s`" % b for b in ran) or "none"),
           "| not run | %s |" % (", ".join("`%s`" % b for b in not_ran) or "none"), "",
           methods, "", "## Results", ""]
    known = [k for k, _, _ in SECTIONS]
    for key, bench, title in SECTIONS + [(k, "?", "`%s`" % k) for k in sorted(results) if k not in known]:
        out.append("### %s" % title)
        out.append("")
        if key in results:
            out.append("`%s` in results.json, from `%s`." % (key, bench))
            out.append("")
            out.append(render(key, results[key]))
        else:
            out.append("Not run in this run (`%s` wrote no `%s`)." % (bench, key))
        out.append("")
    g = goals(results)
    out += ["## Goals", "",
            "Judged from the figures above. Met %d, missed %d, not run %d." % (
                sum(v == "met" for _, _, v in g), sum(v != "met" and v != "not run" for _, _, v in g),
                sum(v == "not run" for _, _, v in g)), "",
            table([{"goal": x, "measured": m, "verdict": v, "what limits it": limit_of(x) if v == "**missed**" else ""}
                   for x, m, v in g], ["goal", "measured", "verdict", "what limits it"]), "",
            "The benchmarks' own `goal missed:` lines in this run:", ""]
    out += ["- %s" % line for line in missed_lines] if missed_lines else ["- none"]
    return "\n".join(out) + "\n"


def main():
    p = argparse.ArgumentParser(description="Write BENCHMARKS.md from out/bench/results.json.")
    p.add_argument("--results", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--logs", help="directory of the bench_*.log files (their 'goal missed:' lines)")
    p.add_argument("--load", help="/proc/loadavg at the start of the run")
    p.add_argument("--seconds", help="benchmark time of the run")
    p.add_argument("--command", help="how the run was started (markdown)")
    p.add_argument("--benches", help="comma-separated benchmarks that ran (default: from the keys)")
    p.add_argument("--repo", default=os.path.dirname(os.path.dirname(HERE)))
    p.add_argument("--date")
    a = p.parse_args()
    try:
        with open(a.results) as f:
            results = json.load(f)
    except (OSError, ValueError) as e:
        print("benchmarks_md.py: cannot read %s: %s" % (a.results, e), file=sys.stderr)
        return 1
    if not isinstance(results, dict):
        print("benchmarks_md.py: %s is not a JSON object" % a.results, file=sys.stderr)
        return 1
    missed = []
    if a.logs:
        for log in sorted(glob.glob(os.path.join(a.logs, "bench_*.log"))):
            name = os.path.basename(log)[:-4]
            with open(log, errors="replace") as f:
                missed += ["`%s`: %s" % (name, line.strip()[len("goal missed: "):]) for line in f
                           if line.startswith("goal missed: ")]
    text = generate(results, a, missed)
    tmp = a.out + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, a.out)
    print("benchmarks_md.py: wrote %s (%d keys of %s)" % (a.out, len(results), a.results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
