// Writes the replay fixtures of tests/fixtures/replay/ from urdf/dacr.urdf and joint
// values chosen here, and (with --synthetic OUT) a run the size of mode2's (460 steps,
// 9 links) for measuring. Run from viewer/ after `npm ci`: node dev/fixtures.mjs
//
// The poses come from the URDF's own forward kinematics; the closest pairs and the
// episodes from the collision shapes' support points (exact against the laneway's
// planes, and exact arm to arm for the mirror-image arms of collision.json).

import { readFileSync, writeFileSync, mkdirSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { Euler, Matrix4, Quaternion, Vector3 } from 'three';

const here = dirname(fileURLToPath(import.meta.url));
const repo = join(here, '..', '..');
const out = join(repo, 'tests', 'fixtures', 'replay');

// ------------------------------------------------------------ URDF (this file's subset)

function attr(tag, name) {
  const m = tag.match(new RegExp(`\\b${name}="([^"]*)"`));
  return m ? m[1] : null;
}
function nums(s, n) {
  const v = (s ?? '').trim().split(/\s+/).map(Number);
  return v.length === n && v.every(Number.isFinite) ? v : new Array(n).fill(0);
}
function originOf(xml) {
  const o = xml.match(/<origin\b[^>]*>/);
  const xyz = nums(o && attr(o[0], 'xyz'), 3);
  const rpy = nums(o && attr(o[0], 'rpy'), 3);
  const q = new Quaternion().setFromEuler(new Euler(rpy[0], rpy[1], rpy[2], 'ZYX'));
  return new Matrix4().compose(new Vector3(...xyz), q, new Vector3(1, 1, 1));
}

export function readUrdf(path) {
  const text = readFileSync(path, 'utf8').replace(/<!--[\s\S]*?-->/g, '');
  const links = [];
  for (const m of text.matchAll(/<link\b[^>]*name="([^"]+)"[^>]*>([\s\S]*?)<\/link>/g)) {
    const shapes = [];
    for (const c of m[2].matchAll(/<collision\b[^>]*>([\s\S]*?)<\/collision>/g)) {
      const origin = originOf(c[1]);
      const box = c[1].match(/<box\b[^>]*>/);
      const cyl = c[1].match(/<cylinder\b[^>]*>/);
      if (box) shapes.push({ kind: 'box', size: nums(attr(box[0], 'size'), 3), origin });
      else if (cyl)
        shapes.push({ kind: 'cylinder', radius: Number(attr(cyl[0], 'radius')), length: Number(attr(cyl[0], 'length')), origin });
    }
    links.push({ name: m[1], shapes });
  }
  const joints = [];
  for (const m of text.matchAll(/<joint\b([^>]*)>([\s\S]*?)<\/joint>/g)) {
    joints.push({
      name: attr(m[1], 'name'),
      type: attr(m[1], 'type'),
      parent: attr(m[2].match(/<parent\b[^>]*>/)[0], 'link'),
      child: attr(m[2].match(/<child\b[^>]*>/)[0], 'link'),
      origin: originOf(m[2]),
      axis: new Vector3(...nums(attr((m[2].match(/<axis\b[^>]*>/) ?? [''])[0], 'xyz') ?? '1 0 0', 3)),
    });
  }
  return { links, joints };
}

/** World matrices of every link for joint values q (by joint name). */
export function forward(robot, q) {
  const world = new Map([[robot.links[0].name, new Matrix4()]]);
  let grew = true;
  while (grew) {
    grew = false;
    for (const j of robot.joints) {
      if (world.has(j.child) || !world.has(j.parent)) continue;
      const v = q[j.name] ?? 0;
      const motion = new Matrix4();
      if (j.type === 'revolute' || j.type === 'continuous') motion.makeRotationAxis(j.axis.clone().normalize(), v);
      else if (j.type === 'prismatic') motion.makeTranslation(j.axis.x * v, j.axis.y * v, j.axis.z * v);
      world.set(j.child, world.get(j.parent).clone().multiply(j.origin).multiply(motion));
      grew = true;
    }
  }
  return world;
}

// ------------------------------------------------------------ geometry

const r4 = (v) => Math.round(v * 1e4) / 1e4 + 0; // 0.1 mm (and no -0)
const r5 = (v) => Math.round(v * 1e5) / 1e5 + 0; // quaternions

function poseOf(m) {
  const p = new Vector3();
  const q = new Quaternion();
  m.decompose(p, q, new Vector3());
  if (q.w < 0) q.set(-q.x, -q.y, -q.z, -q.w);
  return [r4(p.x), r4(p.y), r4(p.z), r5(q.x), r5(q.y), r5(q.z), r5(q.w)];
}

/** The point of a shape (at world matrix m) furthest along the unit direction n. */
function support(shape, m, n) {
  const w = m.clone().multiply(shape.origin);
  const c = new Vector3().setFromMatrixPosition(w);
  const ex = new Vector3().setFromMatrixColumn(w, 0).normalize();
  const ey = new Vector3().setFromMatrixColumn(w, 1).normalize();
  const ez = new Vector3().setFromMatrixColumn(w, 2).normalize();
  if (shape.kind === 'box') {
    const [sx, sy, sz] = shape.size;
    return c
      .addScaledVector(ex, (Math.sign(ex.dot(n)) * sx) / 2)
      .addScaledVector(ey, (Math.sign(ey.dot(n)) * sy) / 2)
      .addScaledVector(ez, (Math.sign(ez.dot(n)) * sz) / 2);
  }
  const an = ez.dot(n);
  const radial = n.clone().addScaledVector(ez, -an);
  if (radial.lengthSq() > 1e-12) radial.normalize();
  return c.addScaledVector(ez, (Math.sign(an) * shape.length) / 2).addScaledVector(radial, shape.radius);
}

/** Laneway surfaces as planes {name, n (unit, into the rock), offset}: rock where n.p >= offset. */
function planes(l, faceX) {
  const top = l.floor + l.wall_height;
  const ps = [
    { name: 'floor', n: new Vector3(0, 0, -1), offset: -l.floor },
    { name: 'left_wall', n: new Vector3(0, 1, 0), offset: l.center_y + l.width / 2 },
    { name: 'right_wall', n: new Vector3(0, -1, 0), offset: -(l.center_y - l.width / 2) },
  ];
  if (l.shape === 'rectangular') ps.push({ name: 'roof', n: new Vector3(0, 0, 1), offset: top });
  if (faceX !== undefined) ps.push({ name: 'face', n: new Vector3(1, 0, 0), offset: faceX });
  return ps;
}

function group(name) {
  return name.startsWith('left_') ? 'left' : name.startsWith('right_') ? 'right' : 'platform';
}
function isArm(name) {
  return group(name) !== 'platform';
}

function linksJson(robot) {
  return robot.links.map((l) => ({
    name: l.name,
    group: group(l.name),
    shapes: l.shapes.map((s) => {
      const o = poseOf(s.origin);
      if (s.kind === 'box') return { kind: 'box', size: s.size, origin: o };
      const c = { kind: 'cylinder', radius: s.radius, length: s.length, origin: o };
      if (l.name.endsWith('_cutter')) c.drum = true;
      return c;
    }),
  }));
}

/** Episodes from a sampled signed distance: [ {t, d, a, b}, ...] per pair, by clearance. */
function episodesFrom(samples, clearance, between, cutting) {
  const out = [];
  let open = null;
  for (const s of samples) {
    const kind = s.d < 0 ? (cutting ? 'cutting' : 'collision') : s.d < clearance ? 'proximity' : null;
    if (open && (kind !== open.kind || s.a !== open.a || s.b !== open.b)) {
      out.push(open);
      open = null;
    }
    if (kind && !open) open = { kind, between, a: s.a, b: s.b, start: s.t, end: s.t, min_distance: s.d };
    if (open) {
      open.end = s.t;
      open.min_distance = Math.min(open.min_distance, s.d);
    }
  }
  if (open) out.push(open);
  return out.map((e) => ({ ...e, start: r4(e.start), end: r4(e.end), min_distance: r4(e.min_distance) }));
}

/** The closest arm-wall pair over every arm shape and surface (plane distances are exact). */
function armWall(robot, world, ps, names, skipFace) {
  let best = null;
  robot.links.forEach((l) => {
    if (!isArm(l.name)) return;
    for (const s of l.shapes)
      for (const p of ps) {
        if (skipFace && p.name === 'face') continue;
        const a = support(s, world.get(l.name), p.n);
        const d = p.offset - p.n.dot(a);
        if (!best || d < best.d) best = { d, a, b: a.clone().addScaledVector(p.n, d), la: l.name, lb: p.name };
      }
  });
  return best && { ...best, pair: [names.indexOf(best.la), names.indexOf(best.lb)] };
}

/** Arm to arm for mirror-image arms: twice the least y of the left arm's shapes. */
function armArmMirror(robot, world, names) {
  let best = null;
  const down = new Vector3(0, -1, 0);
  for (const l of robot.links) {
    if (group(l.name) !== 'left') continue;
    for (const s of l.shapes) {
      const a = support(s, world.get(l.name), down);
      if (!best || a.y < best.a.y) best = { a, la: l.name };
    }
  }
  const b = new Vector3(best.a.x, -best.a.y, best.a.z);
  const lb = best.la.replace('left_', 'right_');
  return { d: 2 * best.a.y, a: best.a, b, la: best.la, lb, pair: [names.indexOf(best.la), names.indexOf(lb)] };
}

/** A shape's world centre and unit axes. */
function frameOf(shape, m) {
  const w = m.clone().multiply(shape.origin);
  return {
    c: new Vector3().setFromMatrixPosition(w),
    axes: [0, 1, 2].map((i) => new Vector3().setFromMatrixColumn(w, i).normalize()),
  };
}

/**
 * Arm to arm in general: over every left-right pair of shapes, the widest gap between
 * their projections on a set of axes (the centre line, the world axes, the shapes' own
 * axes and their cross products). A lower bound of the true distance, exact when the
 * closest features face each other; negative only when every axis overlaps. The points
 * are the two shapes' support points along the best axis.
 */
function armArmEstimate(robot, world, names) {
  let best = null;
  for (const la of robot.links) {
    if (group(la.name) !== 'left') continue;
    for (const lb of robot.links) {
      if (group(lb.name) !== 'right') continue;
      for (const sa of la.shapes)
        for (const sb of lb.shapes) {
          const fa = frameOf(sa, world.get(la.name));
          const fb = frameOf(sb, world.get(lb.name));
          const axes = [fb.c.clone().sub(fa.c), new Vector3(1, 0, 0), new Vector3(0, 1, 0), new Vector3(0, 0, 1), ...fa.axes, ...fb.axes];
          for (const x of fa.axes) for (const y of fb.axes) axes.push(new Vector3().crossVectors(x, y));
          let pair = null;
          for (const axis of axes) {
            if (axis.lengthSq() < 1e-10) continue;
            const n = axis.clone().normalize();
            if (n.dot(fb.c.clone().sub(fa.c)) < 0) n.negate();
            const a = support(sa, world.get(la.name), n);
            const b = support(sb, world.get(lb.name), n.clone().negate());
            const d = b.clone().sub(a).dot(n);
            if (!pair || d > pair.d) pair = { d, a, b };
          }
          if (!best || pair.d < best.d) best = { ...pair, la: la.name, lb: lb.name };
        }
    }
  }
  return { ...best, pair: [names.indexOf(best.la), names.indexOf(best.lb)] };
}

// ------------------------------------------------------------ a run

/**
 * Builds a replay document. `joints(t)` gives joint values at time t; `steps` the
 * control-step times; `planSteps` the planned times (the plan may run past the last step).
 */
function run({ title, robot, steps, planSteps = steps, joints, laneway = null, face = null, clearance = { arm_arm: 0.2, arm_wall: 0.1 }, mirror = false, faceGrid = null, deviation = 0.004, sampleDt = 0.02 }) {
  const surfaces = laneway ? planes(laneway, face ? face.x : undefined) : [];
  const names = robot.links.map((l) => l.name);
  if (laneway) names.push(...surfaces.filter((p) => p.name !== 'face').map((p) => p.name), ...(laneway.shape === 'arched' ? ['arch'] : []));
  if (face) names.push('face');
  const head = (world, arm) => new Vector3().setFromMatrixPosition(world.get(`${arm}_cutter`));

  const doc = { format: 1, title, times: steps.map(r4), links: linksJson(robot), poses: [], laneway: null, face: null };
  if (laneway) doc.laneway = { ...laneway };
  const paths = { planned: { left: [], right: [] }, measured: { left: [], right: [] } };
  const closest = { arm_arm: { points: [], distance: [], pair: [] } };
  if (laneway) closest.arm_wall = { points: [], distance: [], pair: [] };

  for (const t of planSteps) {
    const w = forward(robot, joints(t));
    for (const arm of ['left', 'right']) paths.planned[arm].push(...head(w, arm).toArray().map(r4));
  }
  steps.forEach((t, k) => {
    const w = forward(robot, joints(t));
    doc.poses.push(robot.links.flatMap((l) => poseOf(w.get(l.name))));
    for (const arm of ['left', 'right']) {
      // the measured head: the pose's, off the plan by a small, smooth tracking error
      const h = head(w, arm);
      if (k > 0) h.add(new Vector3(Math.sin(1.3 * t), Math.cos(0.7 * t), Math.sin(0.4 * t + 1)).multiplyScalar(deviation));
      paths.measured[arm].push(...h.toArray().map(r4));
    }
    const aa = mirror ? armArmMirror(robot, w, names) : armArmEstimate(robot, w, names);
    closest.arm_arm.points.push(...aa.a.toArray().map(r4), ...aa.b.toArray().map(r4));
    closest.arm_arm.distance.push(r4(aa.d));
    closest.arm_arm.pair.push(aa.pair);
    if (laneway) {
      const aw = armWall(robot, w, surfaces, names, true);
      closest.arm_wall.points.push(...aw.a.toArray().map(r4), ...aw.b.toArray().map(r4));
      closest.arm_wall.distance.push(r4(aw.d));
      closest.arm_wall.pair.push(aw.pair);
    }
  });

  // episodes from a finer sampling, as the monitor's physics steps would find them
  const aaSamples = [];
  const awSamples = [];
  const cutSamples = { left: [], right: [] };
  const tEnd = steps[steps.length - 1];
  for (let i = 0; steps[0] + i * sampleDt <= tEnd + 1e-9; i++) {
    const t = steps[0] + i * sampleDt;
    const w = forward(robot, joints(t));
    const aa = mirror ? armArmMirror(robot, w, names) : armArmEstimate(robot, w, names);
    aaSamples.push({ t, d: aa.d, a: aa.la, b: aa.lb });
    if (laneway) {
      const aw = armWall(robot, w, surfaces, names, true);
      awSamples.push({ t, d: aw.d, a: aw.la, b: aw.lb });
    }
    if (face)
      for (const arm of ['left', 'right']) {
        const l = robot.links.find((x) => x.name === `${arm}_cutter`);
        const drum = l.shapes.find((s) => s.kind === 'cylinder');
        const a = support(drum, w.get(l.name), new Vector3(1, 0, 0));
        cutSamples[arm].push({ t, d: face.x - a.x, a: l.name, b: 'face' });
      }
  }
  doc.episodes = [
    ...episodesFrom(aaSamples, clearance.arm_arm, 'arm_arm', false),
    ...episodesFrom(awSamples, clearance.arm_wall, 'arm_wall', false),
    ...episodesFrom(cutSamples.left, 0, 'arm_wall', true),
    ...episodesFrom(cutSamples.right, 0, 'arm_wall', true),
  ].sort((a, b) => a.start - b.start);

  if (face) {
    doc.face = { x: face.x };
    if (faceGrid) {
      doc.face.grid = faceGrid;
      doc.face.frames = faceFrames(robot, joints, steps, face.x, faceGrid, face.steady);
    }
  }
  doc.paths = paths;
  doc.closest = closest;
  doc.names = names;
  // keys in the order FORMAT.md lists them
  const ordered = {};
  for (const key of ['format', 'title', 'times', 'links', 'poses', 'laneway', 'face', 'paths', 'closest', 'names', 'episodes']) ordered[key] = doc[key];
  return ordered;
}

/** The rock the drums' front discs swept beyond face.x, as per-step frames of changed cells. */
function faceFrames(robot, joints, steps, faceX, g, steady = false) {
  const depth = new Int32Array(g.ny * g.nz);
  const frames = [];
  for (const t of steps) {
    const w = forward(robot, joints(t));
    const changed = new Map();
    for (const arm of ['left', 'right']) {
      const l = robot.links.find((x) => x.name === `${arm}_cutter`);
      const drum = l.shapes.find((s) => s.kind === 'cylinder');
      const m = w.get(l.name).clone().multiply(drum.origin);
      const c = new Vector3().setFromMatrixPosition(m);
      const ax = new Vector3().setFromMatrixColumn(m, 2).normalize();
      if (ax.x < 0) ax.negate();
      const front = c.clone().addScaledVector(ax, drum.length / 2);
      for (let iz = 0; iz < g.nz; iz++)
        for (let iy = 0; iy < g.ny; iy++) {
          const y = g.y0 + (iy + 0.5) * g.cell;
          const z = g.z0 + (iz + 0.5) * g.cell;
          const rr = drum.radius * drum.radius - (y - front.y) ** 2 - (z - front.z) ** 2;
          if (rr <= 0) continue;
          const i = iy + g.ny * iz;
          // the drum's rounded front: deepest on its axis; steady: every covered cell 2 mm
          // deeper per step, as at mode 2's rail feed of 0.02 m/s (for sizing the data)
          const d = steady
            ? depth[i] + 2
            : Math.round((front.x - faceX - (drum.radius - Math.sqrt(rr)) * 0.6) * 1000);
          if (d > depth[i]) {
            depth[i] = d;
            changed.set(i, d);
          }
        }
    }
    if (changed.size) {
      const cells = [...changed.keys()].sort((a, b) => a - b);
      frames.push({ t: r4(t), cells, depth: cells.map((i) => changed.get(i)) });
    }
  }
  return frames;
}

// ------------------------------------------------------------ output

/** JSON with arrays of numbers on one line and one pose row per line. */
function pretty(v, indent = '') {
  const inner = indent + '  ';
  if (Array.isArray(v)) {
    if (v.every((x) => x === null || typeof x !== 'object')) return JSON.stringify(v);
    return `[\n${v.map((x) => inner + pretty(x, inner)).join(',\n')}\n${indent}]`;
  }
  if (v && typeof v === 'object') {
    const keys = Object.keys(v);
    if (JSON.stringify(v).length < 100) return JSON.stringify(v);
    return `{\n${keys.map((k) => `${inner}${JSON.stringify(k)}: ${pretty(v[k], inner)}`).join(',\n')}\n${indent}}`;
  }
  return JSON.stringify(v);
}

function write(path, doc, compact = false) {
  mkdirSync(dirname(path), { recursive: true });
  const text = compact ? JSON.stringify(doc) : pretty(doc) + '\n';
  writeFileSync(path, text);
  return text.length;
}

const range = (n, dt, t0 = 0) => Array.from({ length: n }, (_, i) => t0 + i * dt);
const lerp = (a, b, s) => a + (b - a) * s;
const smooth = (s) => s * s * s * (10 + s * (-15 + 6 * s)); // quintic, zero velocity and acceleration at the ends

/** Joint-space points [q2, q3, a3, q5, q6, a6] and steps per segment, quintic in between. */
function jointPath(points, segSteps, dt, railSpeed) {
  const ends = [0];
  for (const s of segSteps) ends.push(ends[ends.length - 1] + s * dt);
  return (t) => {
    let i = 0;
    while (i < segSteps.length - 1 && t > ends[i + 1]) i++;
    const s = smooth(Math.min(1, Math.max(0, (t - ends[i]) / (ends[i + 1] - ends[i]))));
    const q = points[i].map((v, j) => lerp(v, points[i + 1][j], s));
    return { rail: railSpeed * t, left_yaw: q[0], left_pitch: q[1], left_boom: q[2], right_yaw: q[3], right_pitch: q[4], right_boom: q[5] };
  };
}

function main() {
  const robot = readUrdf(join(repo, 'urdf', 'dacr.urdf'));
  const arg = process.argv.indexOf('--synthetic');
  if (arg > 0) return synthetic(robot, process.argv[arg + 1]);
  const sizes = {};

  // collision.json: both arms swing into the middle together and back (limits lifted,
  // as scenarios/collision_synchronous_swing.ron); the drums meet on the centre line.
  const swing = (t) => {
    const s = t <= 4 ? t / 4 : (8 - t) / 4; // 0 -> 1 -> 0 over 8 s
    const q = -1.0 - 0.72 * s;
    return { left_yaw: q, left_pitch: 0.3, left_boom: 4.5, right_yaw: -q, right_pitch: 0.3, right_boom: 4.5 };
  };
  sizes.collision = write(
    join(out, 'collision.json'),
    run({
      title: 'collision fixture: synchronous swing',
      robot,
      steps: range(33, 0.25),
      joints: swing,
      laneway: { shape: 'rectangular', center_y: 0, width: 12, wall_height: 6, arch_rise: 0, floor: -1.9, x_range: [-4, 9] },
      mirror: true,
    }),
  );

  // plain.json: one step, no laneway, no face, no episodes
  sizes.plain = write(
    join(out, 'plain.json'),
    run({
      title: 'plain fixture: one step',
      robot,
      steps: [0],
      joints: () => ({ left_yaw: -1.2, left_pitch: 0.4, left_boom: 4.3, right_yaw: 1.1, right_pitch: 0.2, right_boom: 4.6 }),
      mirror: false,
    }),
  );

  // face.json: the rail advances while each arm sweeps out and back across its side of
  // an arched laneway's face; the drums cut it.
  const faceJoints = (t) => {
    const s = Math.sin((Math.PI * t) / 6) ** 2;
    return {
      rail: 0.08 * t,
      left_yaw: -Math.PI / 2 + 0.55 * s,
      left_pitch: 0.25 + 0.25 * (t / 12),
      left_boom: 4.5,
      right_yaw: Math.PI / 2 - 0.45 * s,
      right_pitch: 0.1 + 0.1 * (t / 12),
      right_boom: 4.6,
    };
  };
  sizes.face = write(
    join(out, 'face.json'),
    run({
      title: 'face fixture: arched laneway, cut face',
      robot,
      steps: range(25, 0.5),
      joints: faceJoints,
      laneway: { shape: 'arched', center_y: 0, width: 10, wall_height: 4, arch_rise: 2.5, floor: -1.9, x_range: [-4, 5.9] },
      face: { x: 5.9 },
      faceGrid: { y0: -5, z0: -1.9, cell: 0.2, ny: 50, nz: 42 },
    }),
  );

  // failed.json: a plan of 30 steps of which the run did 12 before it stopped
  const plan = range(30, 0.5);
  sizes.failed = write(
    join(out, 'failed.json'),
    run({
      title: 'failed fixture: stopped after 12 of 30 steps',
      robot,
      steps: plan.slice(0, 12),
      planSteps: plan,
      joints: faceJoints,
      laneway: { shape: 'rectangular', center_y: 0.5, width: 11, wall_height: 6, arch_rise: 0, floor: -1.9, x_range: [-4, 7] },
      face: { x: 6.2 },
    }),
  );
  // empty.json: a run that stopped before its first control step
  const empty = run({ title: 'empty fixture: no steps', robot, steps: [0], planSteps: plan, joints: faceJoints });
  for (const key of ['times', 'poses', 'episodes']) empty[key] = [];
  empty.paths.measured = { left: [], right: [] };
  empty.closest = { arm_arm: { points: [], distance: [], pair: [] } };
  sizes.empty = write(join(out, 'empty.json'), empty);
  console.log(Object.entries(sizes).map(([k, v]) => `${k}.json ${v} bytes`).join('\n'));
}

/** mode2's S path, 460 steps, in the section of scenarios/collision_narrow_laneway.ron; 9 links. */
function synthetic(robot, path) {
  // a ninth link: a cabin on the carriage
  robot.links.push({ name: 'cabin', shapes: [{ kind: 'box', size: [1.2, 1.0, 1.0], origin: new Matrix4().makeTranslation(-2.4, 0, 0) }] });
  robot.joints.push({ name: 'cabin_mount', type: 'fixed', parent: 'carriage', child: 'cabin', origin: new Matrix4(), axis: new Vector3(1, 0, 0) });
  const h = Math.PI / 2;
  const p = [1.0471975511965976, 0.6981317007977318, 0.3490658503988659, 0];
  const points = [
    [0, p[0], 4.88, 0, p[0], 4.88],
    [-h, p[0], 4.08, h, p[0], 4.08],
    [-h, p[1], 4.08, h, p[1], 4.08],
    [0, p[1], 4.88, 0, p[1], 4.88],
    [0, p[2], 4.88, 0, p[2], 4.88],
    [-h, p[2], 4.08, h, p[2], 4.08],
    [-h, p[3], 4.08, h, p[3], 4.08],
    [0, p[3], 4.88, 0, p[3], 4.88],
  ];
  const joints = jointPath(points, [100, 20, 100, 20, 100, 20, 100], 0.1, 0.02);
  const steps = range(460, 0.1);
  const laneway = { shape: 'rectangular', center_y: 1, width: 14, wall_height: 8, arch_rise: 0, floor: -1.9, x_range: [-6, 6.3] };
  const base = { title: 'synthetic mode2, 460 steps, 9 links', robot, steps, joints, laneway, sampleDt: 0.01 };
  const noFace = run(base);
  const withFace = run({ ...base, face: { x: 6.3 }, faceGrid: { y0: -6, z0: -1.9, cell: 0.1, ny: 140, nz: 80 } });
  const cutting = run({ ...base, face: { x: 6.3, steady: true }, faceGrid: { y0: -6, z0: -1.9, cell: 0.1, ny: 140, nz: 80 } });
  const stem = path.replace(/\.json$/, '');
  const parts = (doc) => Object.fromEntries(Object.entries(doc).map(([k, v]) => [k, JSON.stringify(v).length]));
  const report = {};
  for (const [file, doc] of [
    [path, noFace],
    [`${stem}-face.json`, withFace],
    [`${stem}-cutting.json`, cutting],
  ]) {
    report[file] = { bytes: write(file, doc, true), parts: parts(doc), frames: doc.face ? doc.face.frames.length : 0 };
    if (doc.face && doc.face.frames.length)
      report[file].cellsPerFrame = Math.round(doc.face.frames.reduce((n, f) => n + f.cells.length, 0) / doc.face.frames.length);
  }
  console.log(JSON.stringify(report, null, 1));
}

main();
