"""The physics step at which MuJoCo's mode-2 figures have converged.

    python3 benches/peer/mujoco/study.py [DACR]

DACR is the dacr program (default: target/release/dacr of this repository). The study
runs `dacr scenario mode2.ron` once for the reference trajectory, builds the model
(model.py) and the runner (mode2.c, against the libmujoco of the installed `mujoco`
package), runs the runner at 1, 2, 5, 10, 20, 50 and 100 ms and compares each run with the
1 ms one. The rule is the project's (docs/performance.md): the converged step is the
cheapest whose every figure (each joint RMSE, each of the three minima) is within 2 % of
the 1 ms run's, or within 1 mm / 1 mrad. Everything goes to out/peer/; study.json holds
the runs and the converged step, for timing.py.
"""

import csv
import glob
import json
import os
import subprocess
import sys
from pathlib import Path

import mujoco

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
OUT = ROOT / "out" / "peer"
STEPS = [0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1]
MINIMA = ["arm_arm", "arm_platform", "arm_wall"]
# dacr's summary keys its arm joints by the paper's symbols
PAPER = {"left_yaw": "q2", "left_pitch": "q3", "left_boom": "a3", "right_yaw": "q5", "right_pitch": "q6", "right_boom": "a6"}


def build(dacr):
    """dacr's run (the reference), the model and the runner; the runner's path."""
    OUT.mkdir(parents=True, exist_ok=True)
    run = [str(dacr), "scenario", "mode2.ron", "--quiet", "--out", str(OUT / "dacr_mode2")]
    subprocess.run(run, cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    subprocess.run([sys.executable, str(HERE / "model.py")], check=True)
    mj = os.path.dirname(mujoco.__file__)
    lib = sorted(glob.glob(os.path.join(mj, "libmujoco.so*")))[0]  # the wheel ships a versioned name only
    runner = OUT / "mode2"
    cc = ["cc", "-O2", "-std=c11", "-Wall", f"-I{mj}/include", "-o", str(runner), str(HERE / "mode2.c"), lib]
    subprocess.run(cc + [f"-Wl,-rpath,{mj}", "-lm"], check=True)
    return runner


def run(runner, step):
    out = OUT / f"mujoco_{step * 1000:g}ms.csv"
    done = subprocess.run([str(runner), str(OUT), repr(step), str(out)], check=True, capture_output=True, text=True)
    return json.loads(done.stdout)


def figures(r):
    """Every figure the rule holds, by name, and its unit's scale for printing."""
    f = {j: (v, 1e3) for j, v in r["joint_rmse"].items()}
    f.update({k: (r[f"min_{k}_m"], 1) for k in MINIMA})
    return f


def within(x, x1):
    return abs(x - x1) <= max(0.02 * abs(x1), 1e-3)


def replay_dacr():
    """MuJoCo's model on the joints dacr's own run measured: the largest distance between
    the two programs' cutter-head centres, and the three minima of MuJoCo's queries. The
    check that the kinematics, the geometry and the pairs agree, apart from the controllers."""
    m = mujoco.MjModel.from_xml_path(str(OUT / "dacr_mujoco.xml"))
    d = mujoco.MjData(m)
    joints = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(m.njnt)]
    geom = lambda n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, n)
    heads = {h: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"{side}_cutter") for side, h in [("left", "head_left"), ("right", "head_right")]}
    with open(OUT / "pairs.csv") as f:
        pairs = [(k, geom(a), geom(b)) for k, a, b in csv.reader(f)]
    least, head = {k: float("inf") for k in MINIMA}, 0.0
    with open(OUT / "dacr_mode2" / "timeseries.csv") as f:
        for row in csv.DictReader(f):
            d.qpos[:] = [float(row[f"q.{j}"]) for j in joints]
            mujoco.mj_kinematics(m, d)
            for h, b in heads.items():
                head = max(head, max(abs(d.xpos[b][i] - float(row[f"{h}.{c}"])) for i, c in enumerate("xyz")))
            for k, a, b in pairs:
                least[k] = min(least[k], mujoco.mj_geomDistance(m, d, a, b, 20.0, None))
    return head, least


def main():
    dacr = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "target" / "release" / "dacr"
    runner = build(dacr.resolve())
    runs = {step: run(runner, step) for step in STEPS}
    r1 = runs[STEPS[0]]
    first = figures(r1)
    names = list(first)
    window = f"{r1['rmse_from_step']}..{r1['rmse_from_step'] + r1['error_samples'] - 1}"
    print(f"\n{r1['pairs']} distance pairs, {r1['queries']} queries a run ({r1['checks']} checks); "
          f"joint RMSEs over control steps {window}\n")
    print("| step | " + " | ".join(names) + " | against 1 ms |")
    print("|---|" + "---|" * (len(names) + 1))
    print("| | " + " | ".join("RMSE (mm, mrad)" if s == 1e3 else "min (m)" for _, s in first.values()) + " | |")
    passing = []
    for step, r in runs.items():
        f = figures(r)
        cells = [f"{v * s:.3f}" if s == 1e3 else f"{v:.4f}" for v, s in f.values()]
        off = [n for n in names if not within(f[n][0], first[n][0])]
        moved = lambda group: max(abs(f[n][0] - first[n][0]) * 1e3 for n in group)
        deltas = f"largest change: RMSE {moved([n for n in names if n not in MINIMA]):.3f} mm/mrad, minimum {moved(MINIMA):.2f} mm"
        if not r["stable"]:
            verdict = "unstable"
        elif step == STEPS[0]:
            verdict = ""
        else:
            verdict = (f"out: {', '.join(off)}; " if off else "within; ") + deltas
        if r["stable"] and not off:
            passing.append(step)
        print(f"| {step * 1000:g} ms | " + " | ".join(cells) + f" | {verdict} |")
    converged = max(passing)
    print(f"\nconverged step: {converged * 1000:g} ms (the cheapest within 2 % or 1 mm / 1 mrad of 1 ms)")
    smaller = [s for s in STEPS if s < converged and s not in passing]
    if smaller:
        print(f"note: {', '.join(f'{s * 1000:g} ms' for s in smaller)} below it fail the rule")

    with open(OUT / "dacr_mode2" / "summary.json") as f:
        summary = json.load(f)
    r = runs[converged]
    print(f"\nFor context only (different controllers): joint RMSE from step {summary['rmse_from_step']}, mm or mrad")
    print(f"| joint | dacr, relative-Jacobian controller, {summary['physics_step_s'] * 1000:g} ms "
          f"| MuJoCo, PD servos, {converged * 1000:g} ms |")
    print("|---|---|---|")
    print(f"| rail | | {r['joint_rmse']['rail'] * 1e3:.3f} |")
    for joint, symbol in PAPER.items():
        print(f"| {joint} ({symbol}) | {summary['joint_rmse'][symbol] * 1e3:.3f} | {r['joint_rmse'][joint] * 1e3:.3f} |")
    head, replay = replay_dacr()
    print(f"\nMuJoCo's model on dacr's measured joints: cutter-head centres within {head:.1e} m of dacr's")
    print(f"\n| minimum (m) | dacr's monitor | MuJoCo's queries on dacr's joints | MuJoCo, PD servos, {converged * 1000:g} ms |")
    print("|---|---|---|---|")
    for k in MINIMA:
        print(f"| {k} | {summary[f'min_{k}_distance_m']:.4f} | {replay[k]:.4f} | {r[f'min_{k}_m']:.4f} |")

    study = {"converged_step_s": converged, "runs": {f"{s:g}": runs[s] for s in STEPS}, "replay_head_m": head, "replay_minima_m": replay}
    (OUT / "study.json").write_text(json.dumps(study, indent=1) + "\n")


if __name__ == "__main__":
    main()
