"""Wall time of whole processes: dacr's mode-2 run and the MuJoCo runner, side by side.

    python3 benches/peer/mujoco/timing.py [DACR] [N]

Run study.py first (it builds the runner and finds its converged step). DACR is the dacr
program (default: target/release/dacr of this repository), N the runs of each (default
21). The programs, each a whole process with its outputs:

    dacr scenario mode2.ron --quiet --out out/peer/timing/dacr
        the project's main job: load, simulate at the file's step, monitor, and write
        every default output (summary, time series, figures, report)
    dacr scenario mode2.ron --no-report ...
        the same without report.html
    mode2 out/peer STEP out/peer/timing/mujoco_STEP.csv
        load and compile the MJCF, simulate, query, write its CSV; at the converged
        step, 20 ms (the cheapest within 1 mm / 1 mrad of every figure), 10 ms and 5 ms

are run in rounds, one run of each a round, the order turned by one each round, after one
untimed run of each. Printed: median and quartiles of the wall time, and the median CPU
time (user + system) of each; out/peer/timing.json keeps every run.
"""

import json
import os
import statistics
import subprocess
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
OUT = ROOT / "out" / "peer"


def timed(command):
    """Wall and CPU time of one whole process, s."""
    start = time.perf_counter()
    p = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - start
    if status != 0:
        raise SystemExit(f"{command[0]} failed ({status})")
    return wall, usage.ru_utime + usage.ru_stime


def main():
    dacr = Path(sys.argv[1]).resolve() if len(sys.argv) > 1 else ROOT / "target" / "release" / "dacr"
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 21
    converged = json.loads((OUT / "study.json").read_text())["converged_step_s"]
    (OUT / "timing").mkdir(parents=True, exist_ok=True)
    dacr_run = [str(dacr), "scenario", "mode2.ron", "--quiet", "--out", str(OUT / "timing" / "dacr")]
    programs = {"dacr scenario mode2.ron": dacr_run, "dacr scenario mode2.ron --no-report": dacr_run + ["--no-report"]}
    for step in sorted({converged, 0.02, 0.01, 0.005}, reverse=True):
        label = f"MuJoCo mode2, {step * 1000:g} ms" + (" (converged)" if step == converged else "")
        programs[label] = [str(OUT / "mode2"), str(OUT), repr(step), str(OUT / "timing" / f"mujoco_{step * 1000:g}ms.csv")]
    names = list(programs)
    for name in names:
        timed(programs[name])
    began = datetime.now(timezone.utc)
    runs = {name: [] for name in names}
    for r in range(n):
        for name in names[r % len(names):] + names[: r % len(names)]:
            runs[name].append(timed(programs[name]))
    ended = datetime.now(timezone.utc)

    print(f"{n} runs of each, interleaved, {began:%Y-%m-%d %H:%M}–{ended:%H:%M} UTC, {os.cpu_count()} cores\n")
    print("| program | wall, median (ms) | quartiles (ms) | CPU, median (ms) |")
    print("|---|---|---|---|")
    for name in names:
        wall = [w * 1e3 for w, _ in runs[name]]
        q1, _, q3 = statistics.quantiles(wall, n=4, method="inclusive")
        cpu = statistics.median(c * 1e3 for _, c in runs[name])
        print(f"| {name} | {statistics.median(wall):.1f} | {q1:.1f}–{q3:.1f} | {cpu:.0f} |")
    record = {"began": began.isoformat(), "ended": ended.isoformat(), "cores": os.cpu_count(), "runs": n,
              "commands": programs, "wall_cpu_s": runs}
    (OUT / "timing.json").write_text(json.dumps(record, indent=1) + "\n")


if __name__ == "__main__":
    main()
