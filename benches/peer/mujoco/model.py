"""The DACR and the mode-2 laneway as a MuJoCo model, for the peer comparison.

    python3 benches/peer/mujoco/model.py [TIMESERIES]

Reads `urdf/dacr.urdf` with MuJoCo's URDF importer, adds a position servo (PD) on every
joint, the laneway's surfaces as geoms that collide with nothing, and writes into
`out/peer/`:

    dacr_mujoco.xml   the MJCF, with the start configuration as the keyframe `initial`
    reference.csv     t and the seven desired joint values at each control step, taken
                      from the `q_desired.*` columns of dacr's `timeseries.csv` (TIMESERIES,
                      by default `out/peer/dacr_mode2/timeseries.csv`)
    pairs.csv         the distance queries the runner makes at every control step, as
                      dacr's monitor pairs them (`Monitor::build`): kind, geom, geom

What the importer does with this URDF (checked against the file): it keeps the masses,
inertias and joint frames (each inertia is stored diagonalised, with a rotated inertial
frame: the same tensor), the cylinder along the boom axis, the joint ranges, and maps
each joint's `effort` limit to the joint's actuator force range, so that the servos are
bounded as dacr's motors are; it ignores the velocity limits. By default it fuses the
fixed root `base` into the world body; here it is kept as a body (static, no joint) so
that its geom is named after it. It also discards, by default, every geom that collides
with nothing, which is every geom here once contacts are off; that is turned off too. It
keeps the name `drum` of the first cutter's cylinder only, so every geom is renamed
below. MuJoCo's MJCF writer keeps six significant digits (pi/2 is written 1.5708).
"""

import csv
import math
import sys
from pathlib import Path

import mujoco
import numpy as np

ROOT = Path(__file__).resolve().parents[3]
OUT = ROOT / "out" / "peer"

# scenarios/mode2.ron: the start configuration (rail, then left_yaw .. right_boom)
INITIAL = [0.0, -0.5225, 0.6989, 4.6139, 0.5225, 0.6989, 4.6139]

# scenarios/mode2.ron: a rectangular laneway 16 m wide on the centre line, walls 8 m
# high from the floor at z = -1.9 m, the rock face at x = 7.5 m
FLOOR, WIDTH, WALL_HEIGHT, FACE = -1.9, 16.0, 8.0, 7.5

# Servo bandwidth, rad/s, the same for every joint: kp = OMEGA^2 M_ii, kv = 2 ZETA OMEGA M_ii.
# 2 Hz is well above what the reference asks (its segments last 2 to 10 s) and far inside
# what the step can integrate: OMEGA dt = 0.13 at 10 ms, and the damping term is
# integrated implicitly (implicitfast). The inertia coupling between the joints puts
# the fastest mode of the servoed machine at 1.45 OMEGA at the start
# configuration (M^-1 diag(M) OMEGA^2), still 0.18 rad a step at 10 ms.
OMEGA = 2 * math.pi * 2.0
ZETA = 1.0


def laneway(spec):
    """The laneway's surfaces as planes on the world body. A MuJoCo plane bounds the
    half-space behind its +z axis, so each normal points out of the rock, into the
    laneway, and mj_geomDistance is the signed distance to the rock (dacr's half-spaces)."""
    half = WIDTH / 2
    roof = FLOOR + WALL_HEIGHT
    surfaces = [  # name, a point on it, normal into the laneway, half-size for drawing
        ("floor", [0, 0, FLOOR], [0, 0, 1], [50, half]),
        ("left_wall", [0, half, FLOOR], [0, -1, 0], [50, WALL_HEIGHT]),
        ("right_wall", [0, -half, FLOOR], [0, 1, 0], [50, WALL_HEIGHT]),
        ("roof", [0, 0, roof], [0, 0, -1], [50, half]),
        ("face", [FACE, 0, FLOOR + WALL_HEIGHT / 2], [-1, 0, 0], [WALL_HEIGHT / 2, half]),
    ]
    for name, pos, normal, size in surfaces:
        quat = np.zeros(4)
        mujoco.mju_quatZ2Vec(quat, np.array(normal, dtype=float))
        spec.worldbody.add_geom(
            name=name,
            type=mujoco.mjtGeom.mjGEOM_PLANE,
            pos=pos,
            quat=quat,
            size=[size[0], size[1], 1.0],
            contype=0,
            conaffinity=0,
            rgba=[0.6, 0.55, 0.5, 0.3],
        )
    return [s[0] for s in surfaces]


def distance_pairs(m, surfaces):
    """dacr's monitor pairs (src/sim/monitor/mod.rs, `Monitor::build`) over the geoms."""
    body = lambda name: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)
    name = lambda kind, i: mujoco.mj_id2name(m, kind, i)
    carriage = body("carriage")
    links = range(1, m.nbody)
    parent = lambda b: m.body_parentid[b]

    # an arm is the subtree on one of the carriage's children (the turrets)
    def arm(b):
        while b > 0 and parent(b) != carriage:
            b = parent(b)
        return b if b > 0 else None

    side = {b: (arm(b) if b != carriage else None) for b in links}
    geoms = {b: [name(mujoco.mjtObj.mjOBJ_GEOM, g) for g in range(m.ngeom) if m.geom_bodyid[g] == b] for b in links}
    jointed = lambda a, b: parent(a) == b or parent(b) == a
    arms = sorted({s for s in side.values() if s is not None})
    pairs = []
    # every left-arm shape against every right-arm shape
    for a in (b for b in links if side[b] == arms[0]):
        for b in (b for b in links if side[b] == arms[1]):
            pairs += [("arm_arm", ga, gb) for ga in geoms[a] for gb in geoms[b]]
    # an arm shape against the platform and its own arm's links, except jointed pairs
    for a in (b for b in links if side[b] is not None):
        for b in links:
            platform = side[b] is None
            own_arm = side[b] == side[a] and b > a
            if (platform or own_arm) and not jointed(a, b):
                pairs += [("arm_platform", ga, gb) for ga in geoms[a] for gb in geoms[b]]
    # every arm shape and the moving platform against every surface (the carriage not
    # against the floor it stands on)
    for s in surfaces:
        for b in links:
            moving_platform = side[b] is None and m.body_jntnum[b] > 0
            if side[b] is not None or (moving_platform and s != "floor"):
                pairs += [("arm_wall", g, s) for g in geoms[b]]
    return pairs


def reference(timeseries, joints):
    """t and q_desired of every joint at each control step of dacr's run."""
    with open(timeseries, newline="") as f:
        rows = list(csv.DictReader(f))
    return [[float(r["t"])] + [float(r[f"q_desired.{j}"]) for j in joints] for r in rows]


def main():
    timeseries = Path(sys.argv[1]) if len(sys.argv) > 1 else OUT / "dacr_mode2" / "timeseries.csv"
    spec = mujoco.MjSpec.from_file(str(ROOT / "urdf" / "dacr.urdf"))
    spec.modelname = "dacr_mode2"
    spec.compiler.fusestatic = False
    spec.compiler.discardvisual = False  # else it drops every geom that collides with nothing
    spec.option.timestep = 0.01  # the runner sets its own
    spec.option.gravity = [0, 0, -9.81]
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    # no contacts: dacr's links pass through each other too; only distances are measured
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    for b in spec.bodies[1:]:
        for g in b.geoms:
            cutter = len(b.geoms) > 1
            g.name = f"{b.name}.{'drum' if g.type == mujoco.mjtGeom.mjGEOM_CYLINDER else 'tube'}" if cutter else b.name
            g.contype, g.conaffinity = 0, 0
    surfaces = laneway(spec)

    # the diagonal of the joint-space inertia matrix at the start configuration
    m = spec.compile()
    joints = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(m.njnt)]
    d = mujoco.MjData(m)
    d.qpos[:] = INITIAL
    mujoco.mj_forward(m, d)
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, full)
    for j, joint in enumerate(joints):
        inertia = full[m.jnt_dofadr[j], m.jnt_dofadr[j]]
        act = spec.add_actuator(name=joint, target=joint, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_position(kp=OMEGA**2 * inertia, kv=2 * ZETA * OMEGA * inertia)
        print(f"{joint:12s} M_ii {inertia:10.1f}  kp {OMEGA**2 * inertia:10.4g}  kv {2 * ZETA * OMEGA * inertia:10.4g}")
    spec.add_key(name="initial", qpos=INITIAL, ctrl=INITIAL)

    m = spec.compile()
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "dacr_mujoco.xml").write_text(spec.to_xml())
    with open(OUT / "reference.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["t"] + joints)
        w.writerows([[repr(x) for x in row] for row in reference(timeseries, joints)])
    pairs = distance_pairs(m, surfaces)
    with open(OUT / "pairs.csv", "w", newline="") as f:
        csv.writer(f, lineterminator="\n").writerows(pairs)
    counts = {k: sum(p[0] == k for p in pairs) for k in ("arm_arm", "arm_platform", "arm_wall")}
    print(f"{len(pairs)} distance pairs: " + ", ".join(f"{k} {n}" for k, n in counts.items()))


if __name__ == "__main__":
    main()
