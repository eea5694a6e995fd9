// dacr's 3-D replay: one run's links, laneway, rock face, head paths and closest
// pairs, stepped through in time. Reads the data format of viewer/FORMAT.md.
//
// World frame W: x along the rail towards the face, y to the left, z up, metres.

import {
  AmbientLight,
  BoxGeometry,
  BufferAttribute,
  BufferGeometry,
  Color,
  CylinderGeometry,
  DirectionalLight,
  EdgesGeometry,
  Float32BufferAttribute,
  FrontSide,
  GridHelper,
  Group,
  Line,
  LineBasicMaterial,
  LineDashedMaterial,
  LineSegments,
  Mesh,
  MeshBasicMaterial,
  MeshLambertMaterial,
  Object3D,
  PerspectiveCamera,
  Quaternion,
  Scene,
  SphereGeometry,
  Vector3,
  WebGLRenderer,
} from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import * as P from './palette.js';

const GROUPS = ['left', 'right', 'platform'];
const KINDS = ['collision', 'proximity', 'cutting', 'governor', 'hold'];
// the supervisor's episodes share the timeline's last lane; the page draws them, not the
// scene, so their colours lie outside the scene's palette
const SUPERVISION = { governor: '#8a94a6', hold: '#c8902a' };
const SPEEDS = [0.25, 0.5, 1, 2, 4, 8];
const VIEWS = ['3d', 'front', 'side', 'top'];
const ARCH_FACETS = 64;
const FOV = 40;
// the front, side and top views: a long lens, nearly an elevation
const AXIS_FOV = 5;

// ------------------------------------------------------------------ data checks

class DataError extends Error {}

function fail(where, what) {
  throw new DataError(`replay data: ${where}: ${what}`);
}
function num(v, where) {
  if (typeof v !== 'number' || !Number.isFinite(v)) fail(where, `expected a number, found ${JSON.stringify(v)}`);
  return v;
}
function numArray(v, where, len) {
  if (!Array.isArray(v)) fail(where, 'expected an array');
  if (len !== undefined && v.length !== len) fail(where, `expected ${len} numbers, found ${v.length}`);
  v.forEach((x, i) => num(x, `${where}[${i}]`));
  return v;
}
function opt(v) {
  return v === undefined || v === null ? null : v;
}
/** An array of numbers in which null stands for "none at this step". */
function seriesArray(v, where) {
  if (opt(v) === null) return [];
  if (!Array.isArray(v)) fail(where, 'expected an array');
  v.forEach((x, i) => x === null || num(x, `${where}[${i}]`));
  return v;
}

/** Checks the replay document and fills in what is optional. Throws a DataError. */
export function normalise(d) {
  if (!d || typeof d !== 'object' || Array.isArray(d)) fail('document', 'not a JSON object');
  if (d.format !== 1) fail('format', `${JSON.stringify(d.format)}; this viewer reads format 1`);
  const out = { title: typeof d.title === 'string' ? d.title : '' };

  out.times = numArray(opt(d.times) ?? [], 'times');
  for (let i = 1; i < out.times.length; i++)
    if (out.times[i] < out.times[i - 1]) fail(`times[${i}]`, 'times must not decrease');

  out.links = (opt(d.links) ?? []).map((l, i) => {
    const w = `links[${i}]`;
    if (!l || typeof l.name !== 'string') fail(`${w}.name`, 'expected a string');
    if (!GROUPS.includes(l.group)) fail(`${w}.group`, `${JSON.stringify(l.group)}; one of ${GROUPS.join(', ')}`);
    const shapes = (opt(l.shapes) ?? []).map((s, j) => {
      const ws = `${w}.shapes[${j}]`;
      const origin = opt(s.origin) === null ? [0, 0, 0, 0, 0, 0, 1] : numArray(s.origin, `${ws}.origin`, 7);
      if (s.kind === 'box') return { kind: 'box', size: numArray(s.size, `${ws}.size`, 3), origin, drum: !!s.drum };
      if (s.kind === 'cylinder')
        return {
          kind: 'cylinder',
          radius: num(s.radius, `${ws}.radius`),
          length: num(s.length, `${ws}.length`),
          origin,
          drum: !!s.drum,
        };
      return fail(`${ws}.kind`, `${JSON.stringify(s.kind)}; "box" or "cylinder"`);
    });
    return { name: l.name, group: l.group, shapes };
  });

  out.poses = (opt(d.poses) ?? []).map((row, k) => {
    if (!Array.isArray(row)) fail(`poses[${k}]`, 'expected an array');
    row.forEach((x, i) => x === null || num(x, `poses[${k}][${i}]`));
    return row;
  });

  const lw = opt(d.laneway);
  if (lw === null) out.laneway = null;
  else {
    if (lw.shape !== 'rectangular' && lw.shape !== 'arched')
      fail('laneway.shape', `${JSON.stringify(lw.shape)}; "rectangular" or "arched"`);
    const l = { shape: lw.shape };
    for (const f of ['center_y', 'width', 'wall_height', 'floor']) l[f] = num(lw[f], `laneway.${f}`);
    l.arch_rise = lw.shape === 'arched' ? num(lw.arch_rise, 'laneway.arch_rise') : 0;
    if (l.width <= 0 || l.wall_height <= 0) fail('laneway', 'width and wall_height must be positive');
    if (lw.shape === 'arched' && !(l.arch_rise > 0 && l.arch_rise <= l.width / 2))
      fail('laneway.arch_rise', 'an arch rises more than 0 and at most half the width');
    l.x_range = numArray(lw.x_range, 'laneway.x_range', 2);
    out.laneway = l;
  }

  const fc = opt(d.face);
  if (fc === null) out.face = null;
  else {
    const f = { x: num(fc.x, 'face.x'), grid: null, frames: [] };
    const g = opt(fc.grid);
    if (g !== null) {
      f.grid = {
        y0: num(g.y0, 'face.grid.y0'),
        z0: num(g.z0, 'face.grid.z0'),
        cell: num(g.cell, 'face.grid.cell'),
        ny: num(g.ny, 'face.grid.ny'),
        nz: num(g.nz, 'face.grid.nz'),
      };
      const { ny, nz, cell } = f.grid;
      if (!(cell > 0) || !Number.isInteger(ny) || !Number.isInteger(nz) || ny < 1 || nz < 1)
        fail('face.grid', 'cell > 0 and ny, nz positive integers');
      f.frames = (opt(fc.frames) ?? []).map((fr, i) => {
        const w = `face.frames[${i}]`;
        const cells = numArray(fr.cells, `${w}.cells`);
        const depth = numArray(fr.depth, `${w}.depth`, cells.length);
        cells.forEach((c, j) => {
          if (!Number.isInteger(c) || c < 0 || c >= ny * nz) fail(`${w}.cells[${j}]`, `${c} is not a cell of a ${ny} x ${nz} grid`);
        });
        return { t: num(fr.t, `${w}.t`), cells, depth };
      });
      for (let i = 1; i < f.frames.length; i++)
        if (f.frames[i].t < f.frames[i - 1].t) fail(`face.frames[${i}].t`, 'frames must be in time order');
    }
    out.face = f;
  }

  const paths = opt(d.paths) ?? {};
  out.paths = { planned: {}, measured: {} };
  for (const kind of ['planned', 'measured'])
    for (const arm of ['left', 'right']) {
      const p = opt(opt(paths[kind])?.[arm]);
      if (p !== null) out.paths[kind][arm] = seriesArray(p, `paths.${kind}.${arm}`);
    }

  out.names = opt(d.names) ?? out.links.map((l) => l.name);
  if (!Array.isArray(out.names) || out.names.some((n) => typeof n !== 'string')) fail('names', 'expected an array of strings');

  const closest = opt(d.closest) ?? {};
  out.closest = {};
  for (const kind of ['arm_arm', 'arm_wall']) {
    const c = opt(closest[kind]);
    if (c === null) continue;
    const pair = opt(c.pair) ?? [];
    if (!Array.isArray(pair)) fail(`closest.${kind}.pair`, 'expected an array');
    out.closest[kind] = {
      points: seriesArray(c.points, `closest.${kind}.points`),
      distance: seriesArray(c.distance, `closest.${kind}.distance`),
      pair: pair.map((p, k) => (p === null ? null : numArray(p, `closest.${kind}.pair[${k}]`, 2))),
    };
  }

  out.episodes = (opt(d.episodes) ?? []).map((e, i) => {
    const w = `episodes[${i}]`;
    if (!KINDS.includes(e.kind)) fail(`${w}.kind`, `${JSON.stringify(e.kind)}; one of ${KINDS.join(', ')}`);
    const start = num(e.start, `${w}.start`);
    const end = num(e.end, `${w}.end`);
    if (end < start) fail(w, 'end before start');
    return {
      kind: e.kind,
      between: e.between === 'arm_wall' ? 'arm_wall' : 'arm_arm',
      a: String(e.a ?? ''),
      b: String(e.b ?? ''),
      start,
      end,
      min_distance: typeof e.min_distance === 'number' ? e.min_distance : null,
    };
  });
  return out;
}

// ------------------------------------------------------------------ helpers

function colour(c) {
  return new Color().setRGB(c[0] / 255, c[1] / 255, c[2] / 255, 'srgb');
}
function litMaterial(c, opts = {}) {
  return new MeshLambertMaterial({ color: colour(c), ...opts });
}
function edgeMaterial(c) {
  // an unlit line at the palette's edge factor: the same family as the lit surface
  const k = colour(c).multiplyScalar(P.EDGE);
  return new LineBasicMaterial({ color: k });
}
function at(arr, i) {
  const v = arr[i];
  return typeof v === 'number' ? v : null;
}
function xyz(arr, k) {
  const x = at(arr, 3 * k);
  const y = at(arr, 3 * k + 1);
  const z = at(arr, 3 * k + 2);
  return x === null || y === null || z === null ? null : new Vector3(x, y, z);
}
function fmt(v, digits) {
  return (Math.abs(v) < 0.5 * 10 ** -digits ? 0 : v).toFixed(digits).replace('-', '\u2212');
}
function el(tag, cls, parent, text) {
  const e = document.createElement(tag);
  if (cls) e.className = cls;
  if (text !== undefined) e.textContent = text;
  if (parent) parent.appendChild(e);
  return e;
}

/** The laneway's cross-section outline in (y, z), counter-clockwise, from the right floor corner. */
function sectionOutline(l) {
  const { center_y: c, width: w, floor } = l;
  const top = floor + l.wall_height;
  const pts = [
    [c - w / 2, floor],
    [c + w / 2, floor],
    [c + w / 2, top],
  ];
  if (l.shape === 'arched') {
    const half = w / 2;
    const rise = l.arch_rise;
    const r = (half * half + rise * rise) / (2 * rise);
    const zc = top + rise - r;
    const open = Math.asin(half / r);
    for (let i = 1; i < ARCH_FACETS; i++) {
      const a = open - (2 * open * i) / ARCH_FACETS; // from the left wall top over to the right
      pts.push([c + r * Math.sin(a), zc + r * Math.cos(a)]);
    }
  }
  pts.push([c - w / 2, top]);
  return pts;
}

function insideOutline(pts, y, z) {
  // even-odd rule
  let inside = false;
  for (let i = 0, j = pts.length - 1; i < pts.length; j = i++) {
    const [yi, zi] = pts[i];
    const [yj, zj] = pts[j];
    if (zi > z !== zj > z && y < ((yj - yi) * (z - zi)) / (zj - zi) + yi) inside = !inside;
  }
  return inside;
}

/** The laneway's surfaces extruded along x, each facing into the laneway. */
function lanewayGeometry(outline, x0, x1) {
  const pos = [];
  const n = outline.length;
  for (let i = 0; i < n; i++) {
    const [ya, za] = outline[i];
    const [yb, zb] = outline[(i + 1) % n];
    // A = (x0, a), B = (x0, b), C = (x1, b), D = (x1, a); A C B and A D C face inwards
    pos.push(x0, ya, za, x1, yb, zb, x0, yb, zb);
    pos.push(x0, ya, za, x1, ya, za, x1, yb, zb);
  }
  const g = new BufferGeometry();
  g.setAttribute('position', new Float32BufferAttribute(pos, 3));
  g.computeVertexNormals();
  return g;
}

function lanewayEdges(outline, x0, x1, shape) {
  const pos = [];
  const n = outline.length;
  for (let i = 0; i < n; i++) {
    const [ya, za] = outline[i];
    const [yb, zb] = outline[(i + 1) % n];
    pos.push(x0, ya, za, x0, yb, zb, x1, ya, za, x1, yb, zb);
  }
  // lines along the rail at the corners (the floor's and the wall tops)
  const corners = shape === 'arched' ? [0, 1, 2, n - 1] : [0, 1, 2, 3];
  for (const i of corners) pos.push(x0, outline[i][0], outline[i][1], x1, outline[i][0], outline[i][1]);
  const g = new BufferGeometry();
  g.setAttribute('position', new Float32BufferAttribute(pos, 3));
  return g;
}

/** A flat polygon in the plane x = fx, facing -x (towards the machine). */
function facePlaneGeometry(outline, fx) {
  let cy = 0;
  let cz = 0;
  for (const [y, z] of outline) {
    cy += y / outline.length;
    cz += z / outline.length;
  }
  const pos = [];
  for (let i = 0; i < outline.length; i++) {
    const [ya, za] = outline[i];
    const [yb, zb] = outline[(i + 1) % outline.length];
    pos.push(fx, cy, cz, fx, yb, zb, fx, ya, za); // clockwise seen from +x: faces -x
  }
  const g = new BufferGeometry();
  g.setAttribute('position', new Float32BufferAttribute(pos, 3));
  g.computeVertexNormals();
  return g;
}

// ------------------------------------------------------------------ the face

class FaceGrid {
  constructor(face, outline, material) {
    const g = face.grid;
    this.face = face;
    this.g = g;
    this.depth = new Float64Array(g.ny * g.nz); // mm removed beyond face.x, per cell
    this.applied = 0;
    let max = 0;
    for (const fr of face.frames) for (const d of fr.depth) max = Math.max(max, d);
    this.maxDepth = max;
    const vy = g.ny + 1;
    const vz = g.nz + 1;
    this.vy = vy;
    const pos = new Float32Array(vy * vz * 3);
    for (let iz = 0; iz < vz; iz++)
      for (let iy = 0; iy < vy; iy++) {
        const v = 3 * (iy + vy * iz);
        pos[v] = face.x;
        pos[v + 1] = g.y0 + iy * g.cell;
        pos[v + 2] = g.z0 + iz * g.cell;
      }
    const index = [];
    for (let iz = 0; iz < g.nz; iz++)
      for (let iy = 0; iy < g.ny; iy++) {
        const yc = g.y0 + (iy + 0.5) * g.cell;
        const zc = g.z0 + (iz + 0.5) * g.cell;
        if (outline && !insideOutline(outline, yc, zc)) continue;
        const a = iy + vy * iz;
        const b = a + 1;
        const c = a + 1 + vy;
        const d = a + vy;
        index.push(a, c, b, a, d, c); // clockwise seen from +x: faces -x
      }
    const geom = new BufferGeometry();
    geom.setAttribute('position', new BufferAttribute(pos, 3));
    geom.setAttribute('color', new BufferAttribute(new Float32Array(vy * vz * 3), 3));
    geom.setIndex(index);
    this.geom = geom;
    this.mesh = new Mesh(geom, material);
    this.refresh();
  }

  /** Shows the face as it was at time t: frames with frame.t <= t applied in order. */
  setTime(t) {
    const frames = this.face.frames;
    let changed = false;
    if (this.applied > 0 && frames[this.applied - 1].t > t) {
      this.depth.fill(0);
      this.applied = 0;
      changed = true;
    }
    while (this.applied < frames.length && frames[this.applied].t <= t) {
      const fr = frames[this.applied++];
      for (let j = 0; j < fr.cells.length; j++) this.depth[fr.cells[j]] = fr.depth[j];
      changed = true;
    }
    if (changed) this.refresh();
  }

  refresh() {
    const { ny, nz } = this.g;
    const vy = this.vy;
    const pos = this.geom.attributes.position.array;
    const col = this.geom.attributes.color.array;
    const rgb = new Color();
    for (let iz = 0; iz <= nz; iz++)
      for (let iy = 0; iy <= ny; iy++) {
        // a corner's depth: the mean of the cells around it
        let sum = 0;
        let n = 0;
        for (let dz = -1; dz <= 0; dz++)
          for (let dy = -1; dy <= 0; dy++) {
            const cy = iy + dy;
            const cz = iz + dz;
            if (cy < 0 || cz < 0 || cy >= ny || cz >= nz) continue;
            sum += this.depth[cy + ny * cz];
            n++;
          }
        const depth = sum / n;
        const v = 3 * (iy + vy * iz);
        pos[v] = this.face.x + depth / 1000;
        const c = P.faceRamp(this.maxDepth > 0 ? Math.min(1, depth / this.maxDepth) : 0);
        rgb.setRGB(c[0] / 255, c[1] / 255, c[2] / 255, 'srgb');
        col[v] = rgb.r;
        col[v + 1] = rgb.g;
        col[v + 2] = rgb.b;
      }
    this.geom.attributes.position.needsUpdate = true;
    this.geom.attributes.color.needsUpdate = true;
    this.geom.computeVertexNormals();
    this.geom.computeBoundingSphere();
  }
}

// ------------------------------------------------------------------ styles

const CSS = `
.dacr-rv{font:13px/1.35 system-ui,-apple-system,"Segoe UI",Roboto,Helvetica,Arial,sans-serif;color:#1d2330;
  background:#fff;border:1px solid #cfd5de;border-radius:4px;overflow:hidden;user-select:none}
.dacr-rv-stage{position:relative;overflow:hidden;background:${P.css(P.BACKGROUND)}}
.dacr-rv-stage canvas{display:block}
.dacr-rv-info{position:absolute;left:8px;top:6px;pointer-events:none;font-variant-numeric:tabular-nums;
  text-shadow:0 0 3px #fff,0 0 3px #fff}
.dacr-rv-info b{font-weight:600}
.dacr-rv-legend{position:absolute;right:8px;top:6px;pointer-events:none;background:rgba(255,255,255,.8);
  padding:3px 6px;border-radius:3px;font-size:12px}
.dacr-rv-legend span{display:inline-block;width:10px;height:10px;margin:0 4px 0 8px;vertical-align:-1px;border-radius:2px}
.dacr-rv-label{position:absolute;transform:translate(-50%,-120%);white-space:nowrap;pointer-events:none;
  background:rgba(255,255,255,.88);border:1px solid #8a93a3;border-radius:3px;padding:0 4px;font-size:12px;
  font-variant-numeric:tabular-nums}
.dacr-rv-msg{position:absolute;left:0;right:0;top:45%;text-align:center;color:#555;pointer-events:none}
.dacr-rv-bar{display:flex;flex-wrap:wrap;gap:6px;align-items:center;padding:6px 8px 2px}
.dacr-rv-bar button,.dacr-rv-bar select{font:inherit;padding:2px 8px;border:1px solid #aab3c0;border-radius:3px;
  background:#f6f7f9;color:inherit;cursor:pointer}
.dacr-rv-bar button:hover{background:#e8ecf2}
.dacr-rv-bar .dacr-rv-time{margin-left:auto;font-variant-numeric:tabular-nums}
.dacr-rv-timeline{padding:2px 8px 8px}
.dacr-rv-bands{position:relative;height:24px;margin:0 7px}
.dacr-rv-band{position:absolute;height:5px;min-width:2px;border-radius:1px;cursor:pointer}
.dacr-rv-slider{-webkit-appearance:none;appearance:none;width:100%;height:16px;margin:0;background:transparent}
.dacr-rv-slider::-webkit-slider-runnable-track{height:4px;background:#c5ccd6;border-radius:2px}
.dacr-rv-slider::-webkit-slider-thumb{-webkit-appearance:none;width:14px;height:14px;margin-top:-5px;border-radius:50%;
  background:#2b3442;border:0}
.dacr-rv-slider::-moz-range-track{height:4px;background:#c5ccd6;border-radius:2px}
.dacr-rv-slider::-moz-range-thumb{width:14px;height:14px;border-radius:50%;background:#2b3442;border:0}
`;

function addStyle() {
  if (document.getElementById('dacr-replay-style')) return;
  const s = document.createElement('style');
  s.id = 'dacr-replay-style';
  s.textContent = CSS;
  document.head.appendChild(s);
}

// ------------------------------------------------------------------ the replay

class Replay {
  constructor(container, data) {
    this.d = normalise(data);
    this.container = container;
    this.n = this.d.times.length;
    this.t = this.n ? this.d.times[0] : 0;
    this.k = 0;
    this.playing = false;
    this.speed = 1;
    this.renders = 0;
    this.countsAt = -1;
    this.counts = null;
    this.classify = null;
    this.buildDom();
    this.buildScene();
    this.fitViews();
    this.setView('3d');
    this.apply();
    this.resize();
    this.onResize = () => this.resize();
    window.addEventListener('resize', this.onResize);
    if (typeof ResizeObserver !== 'undefined') {
      this.ro = new ResizeObserver(() => this.resize());
      this.ro.observe(container);
    }
  }

  // ---------------------------------------------------------------- DOM

  buildDom() {
    addStyle();
    const root = el('div', 'dacr-rv', null);
    this.container.textContent = '';
    this.container.appendChild(root);
    this.root = root;
    this.stage = el('div', 'dacr-rv-stage', root);
    this.info = el('div', 'dacr-rv-info', this.stage);
    this.legend = el('div', 'dacr-rv-legend', this.stage);
    const items = [
      ['left arm', P.COLOURS.left],
      ['right arm', P.COLOURS.right],
      ['platform', P.COLOURS.platform],
      ['drum', P.COLOURS.drum],
      ['collision', P.COLOURS.collision],
      ['proximity', P.COLOURS.proximity],
    ];
    if (this.d.face) items.push(['face', P.COLOURS.face]);
    for (const [name, c] of items) {
      el('span', '', this.legend).style.background = P.css(c);
      this.legend.appendChild(document.createTextNode(name));
    }
    if (this.d.face && this.d.face.grid) {
      this.legend.appendChild(el('br'));
      const s = el('span', '', this.legend);
      s.style.background = `linear-gradient(90deg,${P.css(P.COLOURS.face)},${P.css(P.FACE_DEEP)})`;
      s.style.width = '40px';
      let max = 0;
      for (const fr of this.d.face.frames) for (const v of fr.depth) max = Math.max(max, v);
      this.legend.appendChild(document.createTextNode(`depth cut 0\u2013${max} mm`));
    }
    this.labels = {};
    for (const kind of ['arm_arm', 'arm_wall']) {
      const lab = el('div', 'dacr-rv-label', this.stage);
      lab.style.display = 'none';
      this.labels[kind] = lab;
    }
    if (this.n === 0) el('div', 'dacr-rv-msg', this.stage, 'No control steps in this run.');

    const bar = el('div', 'dacr-rv-bar', root);
    this.playBtn = el('button', '', bar, 'Play');
    this.playBtn.type = 'button';
    this.playBtn.title = 'Play or pause the replay';
    this.playBtn.onclick = () => (this.playing ? this.pause() : this.play());
    const speed = el('select', '', bar);
    speed.title = 'Replay speed';
    for (const s of SPEEDS) {
      const o = el('option', '', speed, `${s}\u00d7`);
      o.value = String(s);
      if (s === 1) o.selected = true;
    }
    speed.onchange = () => {
      this.speed = Number(speed.value);
    };
    this.speedSel = speed;
    for (const [v, label, title] of [
      ['front', 'Front', 'Along the rail, looking towards the face (+x)'],
      ['side', 'Side', 'From the right-hand side (looking along +y)'],
      ['top', 'Top', 'From above, face at the top'],
      ['3d', '3-D', 'Back to the starting view'],
    ]) {
      const b = el('button', '', bar, label);
      b.type = 'button';
      b.title = title;
      b.onclick = () => {
        this.setView(v);
        this.requestRender();
      };
    }
    this.timeLabel = el('span', 'dacr-rv-time', bar);

    const tl = el('div', 'dacr-rv-timeline', root);
    this.bands = el('div', 'dacr-rv-bands', tl);
    const slider = el('input', 'dacr-rv-slider', tl);
    slider.type = 'range';
    slider.min = '0';
    slider.max = String(Math.max(0, this.n - 1));
    slider.step = '1';
    slider.value = '0';
    slider.disabled = this.n <= 1;
    slider.title = 'Control step';
    slider.oninput = () => {
      this.pause();
      this.t = this.d.times[Number(slider.value)] ?? 0;
      this.apply();
      this.requestRender();
    };
    this.slider = slider;
    this.playBtn.disabled = this.n <= 1;
    this.buildBands();
  }

  buildBands() {
    const { times, episodes } = this.d;
    if (!this.n) return;
    const t0 = times[0];
    const span = times[this.n - 1] - t0;
    const frac = (t) => (span > 0 ? Math.min(1, Math.max(0, (t - t0) / span)) : 0);
    for (const e of episodes) {
      const b = el('div', 'dacr-rv-band', this.bands);
      const supervised = e.kind in SUPERVISION;
      const lane = Math.min(KINDS.indexOf(e.kind), 3);
      b.style.left = `${100 * frac(e.start)}%`;
      b.style.width = `${100 * (frac(e.end) - frac(e.start))}%`;
      b.style.top = `${1 + lane * 6}px`;
      b.style.background = supervised
        ? SUPERVISION[e.kind]
        : P.css(
            e.kind === 'collision' ? P.COLOURS.collision : e.kind === 'proximity' ? P.COLOURS.proximity : P.COLOURS.face,
          );
      const md = e.min_distance === null ? '' : `, min ${fmt(e.min_distance, 3)} m`;
      const when = `${fmt(e.start, 2)}\u2013${fmt(e.end, 2)} s`;
      b.title = supervised
        ? `${e.kind === 'hold' ? `guard hold, ${e.a} arm` : 'governor slowed the plan'}: ${e.b}, ${when}${md}`
        : `${e.kind}, ${e.between.replace('_', '\u2013')}: ${e.a} \u2013 ${e.b}, ${when}${md}`;
      b.onclick = () => this.setTime(e.start);
    }
  }

  // ---------------------------------------------------------------- scene

  buildScene() {
    const d = this.d;
    const renderer = new WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    renderer.setClearColor(colour(P.BACKGROUND), 1);
    this.renderer = renderer;
    this.stage.insertBefore(renderer.domElement, this.stage.firstChild);

    const scene = new Scene();
    this.scene = scene;
    const camera = new PerspectiveCamera(FOV, 1, 0.05, 2000);
    camera.up.set(0, 0, 1);
    this.camera = camera;
    scene.add(camera);
    scene.add(new AmbientLight(0xffffff, P.AMBIENT * Math.PI));
    // a light that moves with the camera, from above its left shoulder
    const sun = new DirectionalLight(0xffffff, (1 - P.AMBIENT) * Math.PI);
    sun.position.set(-0.35, 0.6, 1);
    const aim = new Object3D();
    aim.position.set(0, 0, -1);
    camera.add(sun, aim);
    sun.target = aim;

    this.controls = new OrbitControls(camera, renderer.domElement);
    this.controls.addEventListener('change', () => this.requestRender());

    // materials: each palette colour lit, plus its edge lines
    this.mats = {};
    for (const key of ['left', 'right', 'platform', 'drum', 'collision', 'proximity'])
      this.mats[key] = { surface: litMaterial(P.COLOURS[key]), edge: edgeMaterial(P.COLOURS[key]) };

    // links
    this.linkObjs = d.links.map((link) => {
      const g = new Group();
      g.name = link.name;
      const meshes = link.shapes.map((s) => {
        let geom;
        if (s.kind === 'box') geom = new BoxGeometry(s.size[0], s.size[1], s.size[2]);
        else {
          geom = new CylinderGeometry(s.radius, s.radius, s.length, 40);
          geom.rotateX(Math.PI / 2); // three's cylinder runs along y, URDF's along z
        }
        const key = s.drum ? 'drum' : link.group;
        const mesh = new Mesh(geom, this.mats[key].surface);
        const o = s.origin;
        mesh.position.set(o[0], o[1], o[2]);
        mesh.quaternion.set(o[3], o[4], o[5], o[6]).normalize();
        const edges = new LineSegments(new EdgesGeometry(geom, 25), this.mats[key].edge);
        mesh.add(edges);
        g.add(mesh);
        return { mesh, edges, key };
      });
      g.visible = false;
      scene.add(g);
      return { group: g, meshes, state: '' };
    });
    this.linkIndex = new Map(d.links.map((l, i) => [l.name, i]));

    // laneway
    const lw = d.laneway;
    this.outline = lw ? sectionOutline(lw) : null;
    if (lw) {
      const x0 = lw.x_range[0];
      const x1 = d.face ? d.face.x : lw.x_range[1];
      if (x1 > x0) {
        const mat = litMaterial(P.COLOURS.laneway, {
          transparent: true,
          opacity: P.LANEWAY_OPACITY,
          depthWrite: false,
          side: FrontSide,
        });
        const mesh = new Mesh(lanewayGeometry(this.outline, x0, x1), mat);
        mesh.renderOrder = 1;
        scene.add(mesh);
        const edges = new LineSegments(
          lanewayEdges(this.outline, x0, x1, lw.shape),
          new LineBasicMaterial({ color: colour(P.LANEWAY_EDGE) }),
        );
        scene.add(edges);
      }
    }

    // face
    this.faceGrid = null;
    if (d.face) {
      const f = d.face;
      if (f.grid) {
        this.faceGrid = new FaceGrid(f, this.outline, new MeshLambertMaterial({ vertexColors: true, side: FrontSide }));
        scene.add(this.faceGrid.mesh);
      } else {
        let outline = this.outline;
        if (!outline) {
          const b = this.robotBox();
          const m = 1.0;
          outline = [
            [b.min.y - m, b.min.z - m],
            [b.max.y + m, b.min.z - m],
            [b.max.y + m, b.max.z + m],
            [b.min.y - m, b.max.z + m],
          ];
        }
        scene.add(new Mesh(facePlaneGeometry(outline, f.x), litMaterial(P.COLOURS.face)));
      }
    }

    // ground grid when there is no laneway, for scale
    if (!lw) {
      const b = this.robotBox();
      const size = Math.max(4, Math.ceil(Math.max(b.max.x - b.min.x, b.max.y - b.min.y) + 4));
      const grid = new GridHelper(size, size, colour(P.OTHER.grid), colour(P.OTHER.grid));
      grid.rotateX(Math.PI / 2);
      grid.position.set((b.min.x + b.max.x) / 2, (b.min.y + b.max.y) / 2, b.min.z);
      scene.add(grid);
    }

    // head paths and markers
    this.markers = {};
    this.measuredLines = {};
    for (const arm of ['left', 'right']) {
      const tint = arm === 'left' ? P.OTHER.pathLeft : P.OTHER.pathRight;
      const dark = arm === 'left' ? P.OTHER.markerLeft : P.OTHER.markerRight;
      const planned = this.pathLine(d.paths.planned[arm], new LineDashedMaterial({ color: colour(tint), dashSize: 0.12, gapSize: 0.08 }));
      if (planned) {
        planned.computeLineDistances();
        scene.add(planned);
      }
      const measured = this.pathLine(d.paths.measured[arm], new LineBasicMaterial({ color: colour(dark) }));
      if (measured) {
        scene.add(measured);
        this.measuredLines[arm] = measured;
      }
      if (d.paths.measured[arm]) {
        const m = new Mesh(new SphereGeometry(0.09, 16, 12), new MeshBasicMaterial({ color: colour(dark) }));
        m.visible = false;
        scene.add(m);
        this.markers[arm] = m;
      }
    }

    // closest pairs
    this.segments = {};
    for (const kind of Object.keys(d.closest)) {
      const g = new BufferGeometry();
      g.setAttribute('position', new BufferAttribute(new Float32Array(6), 3));
      const line = new Line(g, new LineBasicMaterial({ color: colour(kind === 'arm_arm' ? P.OTHER.armArm : P.OTHER.armWall) }));
      line.visible = false;
      line.frustumCulled = false;
      scene.add(line);
      this.segments[kind] = line;
    }
  }

  /** A polyline through the points of a flat xyz array, skipping steps with no point. */
  pathLine(arr, material) {
    if (!arr || arr.length < 6) return null;
    const pts = [];
    const stepToVertex = [];
    for (let k = 0; 3 * k + 2 < arr.length; k++) {
      const p = xyz(arr, k);
      if (p) pts.push(p.x, p.y, p.z);
      stepToVertex.push(pts.length / 3);
    }
    if (pts.length < 6) return null;
    const g = new BufferGeometry();
    g.setAttribute('position', new Float32BufferAttribute(pts, 3));
    const line = new Line(g, material);
    line.userData.stepToVertex = stepToVertex;
    return line;
  }

  /** The bounding box of every link shape over the run, and of the paths. */
  robotBox() {
    if (this._box) return this._box;
    const d = this.d;
    const min = new Vector3(Infinity, Infinity, Infinity);
    const max = new Vector3(-Infinity, -Infinity, -Infinity);
    const grow = (p, r) => {
      min.min(new Vector3(p.x - r, p.y - r, p.z - r));
      max.max(new Vector3(p.x + r, p.y + r, p.z + r));
    };
    const q = new Quaternion();
    const v = new Vector3();
    d.poses.forEach((row) => {
      d.links.forEach((link, i) => {
        const b = 7 * i;
        if (row.length < b + 7 || row.slice(b, b + 7).some((x) => x === null)) return;
        q.set(row[b + 3], row[b + 4], row[b + 5], row[b + 6]).normalize();
        for (const s of link.shapes) {
          v.set(s.origin[0], s.origin[1], s.origin[2]).applyQuaternion(q);
          v.x += row[b];
          v.y += row[b + 1];
          v.z += row[b + 2];
          const r = s.kind === 'box' ? Math.hypot(...s.size) / 2 : Math.hypot(s.radius, s.length / 2);
          grow(v, r);
        }
      });
    });
    for (const kind of ['planned', 'measured'])
      for (const arr of Object.values(d.paths[kind]))
        for (let k = 0; 3 * k + 2 < arr.length; k++) {
          const p = xyz(arr, k);
          if (p) grow(p, 0.1);
        }
    if (!Number.isFinite(min.x)) {
      // nothing to show of the machine: the laneway's start, or the origin
      const l = d.laneway;
      const x = d.face ? d.face.x - 3 : l ? l.x_range[0] + 3 : 0;
      const y = l ? l.center_y : 0;
      const z = l ? l.floor + l.wall_height / 2 : 0;
      min.set(x - 3, y - 3, z - 2);
      max.set(x + 3, y + 3, z + 2);
    }
    this._box = { min, max };
    return this._box;
  }

  // ---------------------------------------------------------------- views

  fitViews() {
    const b = this.robotBox();
    const min = b.min.clone();
    const max = b.max.clone();
    if (this.d.face) max.x = Math.max(max.x, this.d.face.x);
    this.viewBox = { min, max, centre: min.clone().add(max).multiplyScalar(0.5) };
    // the front view frames the whole section as well: its width and its height to the crown
    const l = this.d.laneway;
    const fmin = min.clone();
    const fmax = max.clone();
    if (l) {
      fmin.y = Math.min(fmin.y, l.center_y - l.width / 2);
      fmax.y = Math.max(fmax.y, l.center_y + l.width / 2);
      fmin.z = Math.min(fmin.z, l.floor);
      fmax.z = Math.max(fmax.z, l.floor + l.wall_height + l.arch_rise);
    }
    this.frontBox = { min: fmin, max: fmax, centre: fmin.clone().add(fmax).multiplyScalar(0.5) };
  }

  /**
   * Puts the camera looking at `box` from direction `dir` (towards the camera), with a
   * vertical field of view of `fov` degrees: the axis views take a long lens, so the
   * laneway's near end and the face line up nearly as in a drawing's elevation.
   */
  look(dir, box = this.viewBox, fov = FOV) {
    const cam = this.camera;
    const { min, max, centre } = box;
    cam.fov = fov;
    const back = dir.clone().normalize();
    const fwd = back.clone().negate();
    let right = new Vector3().crossVectors(fwd, cam.up);
    if (right.lengthSq() < 1e-12) right = new Vector3(0, -1, 0);
    right.normalize();
    const up = new Vector3().crossVectors(right, fwd).normalize();
    const tv = Math.tan(((fov / 2) * Math.PI) / 180);
    const th = tv * Math.max(cam.aspect, 0.2);
    let dist = 0;
    for (let i = 0; i < 8; i++) {
      const p = new Vector3(i & 1 ? max.x : min.x, i & 2 ? max.y : min.y, i & 4 ? max.z : min.z).sub(centre);
      const depth = p.dot(back);
      dist = Math.max(dist, depth + Math.abs(p.dot(right)) / th, depth + Math.abs(p.dot(up)) / tv);
    }
    dist = Math.max(dist * 1.06, 1);
    cam.position.copy(centre).addScaledVector(back, dist);
    cam.near = Math.max(0.02, dist / 500);
    cam.far = dist * 50 + 500;
    cam.updateProjectionMatrix();
    this.controls.target.copy(centre);
    cam.lookAt(centre);
    this.controls.update();
  }

  setView(name) {
    if (!VIEWS.includes(name)) name = '3d';
    this.view = name;
    const dirs = {
      '3d': new Vector3(-1, -0.85, 0.7),
      front: new Vector3(-1, 0, 0),
      side: new Vector3(0, -1, 0),
      top: new Vector3(-1e-3, 0, 1),
    };
    if (name === '3d') this.look(dirs[name]);
    else this.look(dirs[name], name === 'front' ? this.frontBox : this.viewBox, AXIS_FOV);
  }

  resize() {
    const w = Math.max(200, this.stage.clientWidth || this.container.clientWidth || 800);
    const h = Math.round(Math.min(Math.max(w * 0.56, 300), Math.max(300, window.innerHeight * 0.8)));
    if (w === this.w && h === this.h) return;
    const first = this.w === undefined;
    this.w = w;
    this.h = h;
    this.renderer.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    if (first) this.setView(this.view);
    this.requestRender();
  }

  // ---------------------------------------------------------------- time

  /** The control step shown at time t: the last one at or before t. */
  stepAt(t) {
    const times = this.d.times;
    if (!this.n) return 0;
    const eps = 1e-9 * Math.max(1, Math.abs(t));
    let lo = 0;
    let hi = this.n - 1;
    if (t + eps < times[0]) return 0;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (times[mid] <= t + eps) lo = mid;
      else hi = mid - 1;
    }
    return lo;
  }

  /**
   * Episodes drawn at step k: those whose interval holds the step's time; an episode
   * that holds no step's time (shorter than a control period) is drawn at the step
   * nearest its middle.
   */
  activeEpisodes(k) {
    if (!this.n) return [];
    if (!this.episodeSteps) {
      const times = this.d.times;
      this.episodeSteps = this.d.episodes.map((e) => {
        let first = this.stepAt(e.start);
        if (times[first] < e.start - 1e-9 * Math.max(1, Math.abs(e.start))) first++;
        const last = this.stepAt(e.end);
        if (first <= last && first < this.n && times[last] >= e.start - 1e-9) return [first, last];
        const mid = (e.start + e.end) / 2;
        let near = this.stepAt(mid);
        if (near + 1 < this.n && Math.abs(times[near + 1] - mid) < Math.abs(times[near] - mid)) near++;
        return [near, near];
      });
    }
    return this.d.episodes.filter((e, i) => this.episodeSteps[i][0] <= k && k <= this.episodeSteps[i][1]);
  }

  apply() {
    const d = this.d;
    const k = this.stepAt(this.t);
    this.k = k;
    const row = d.poses[k] || [];
    // link states from the episodes
    const state = new Array(d.links.length).fill('');
    for (const e of this.activeEpisodes(k)) {
      if (e.kind === 'cutting' || e.kind in SUPERVISION) continue;
      for (const name of [e.a, e.b]) {
        const i = this.linkIndex.get(name);
        if (i === undefined) continue;
        if (e.kind === 'collision' || state[i] === '') state[i] = e.kind;
      }
    }
    this.linkObjs.forEach((lo, i) => {
      const b = 7 * i;
      const pose = row.slice(b, b + 7);
      if (pose.length < 7 || pose.some((x) => typeof x !== 'number')) {
        lo.group.visible = false;
        return;
      }
      lo.group.visible = true;
      lo.group.position.set(pose[0], pose[1], pose[2]);
      lo.group.quaternion.set(pose[3], pose[4], pose[5], pose[6]).normalize();
      if (lo.state !== state[i]) {
        lo.state = state[i];
        for (const m of lo.meshes) {
          const key = state[i] || m.key;
          m.mesh.material = this.mats[key].surface;
          m.edges.material = this.mats[key].edge;
        }
      }
    });
    if (this.faceGrid) this.faceGrid.setTime(this.t);
    for (const arm of ['left', 'right']) {
      const m = this.markers[arm];
      if (m) {
        const p = xyz(d.paths.measured[arm], k);
        m.visible = !!p && this.n > 0;
        if (p) m.position.copy(p);
      }
      const line = this.measuredLines[arm];
      if (line) {
        const s2v = line.userData.stepToVertex;
        line.geometry.setDrawRange(0, s2v[Math.min(k, s2v.length - 1)]);
      }
    }
    this.closestNow = {};
    for (const [kind, c] of Object.entries(d.closest)) {
      const line = this.segments[kind];
      const dist = at(c.distance, k);
      const a = xyz(c.points, 2 * k);
      const bpt = xyz(c.points, 2 * k + 1);
      if (dist === null || !a || !bpt || !this.n) {
        line.visible = false;
        continue;
      }
      const pos = line.geometry.attributes.position;
      pos.setXYZ(0, a.x, a.y, a.z);
      pos.setXYZ(1, bpt.x, bpt.y, bpt.z);
      pos.needsUpdate = true;
      line.visible = true;
      const pair = c.pair[k];
      const names = pair ? pair.map((i) => d.names[i] ?? `#${i}`) : null;
      this.closestNow[kind] = { a, b: bpt, dist, names };
    }
    this.updateText();
  }

  updateText() {
    const d = this.d;
    const n = this.n;
    const tEnd = n ? d.times[n - 1] : 0;
    const tk = n ? d.times[this.k] : 0;
    this.timeLabel.textContent = n
      ? `t = ${fmt(tk, 2)} s / ${fmt(tEnd, 2)} s \u00b7 step ${this.k + 1} of ${n}`
      : 'no steps';
    this.slider.value = String(this.k);
    const lines = [];
    if (d.title) lines.push(`<b>${escapeHtml(d.title)}</b>`);
    for (const [kind, label] of [
      ['arm_arm', 'closest arm\u2013arm'],
      ['arm_wall', 'closest arm\u2013wall'],
    ]) {
      const c = this.closestNow[kind];
      if (c) lines.push(`${label}: ${fmt(c.dist, 3)} m${c.names ? ` (${escapeHtml(c.names.join(' \u2013 '))})` : ''}`);
    }
    const active = this.activeEpisodes(this.k).filter((e) => e.kind !== 'cutting');
    for (const e of active) {
      if (e.kind in SUPERVISION) {
        const what = e.kind === 'hold' ? `guard holds the ${escapeHtml(e.a)} arm` : 'governor';
        lines.push(`<span style="color:${SUPERVISION[e.kind]}">${what}: ${escapeHtml(e.b)}</span>`);
        continue;
      }
      lines.push(`<span style="color:${P.css(e.kind === 'collision' ? P.COLOURS.collision : [190, 100, 0])}">${e.kind}: ${escapeHtml(e.a)} \u2013 ${escapeHtml(e.b)}</span>`);
    }
    this.info.innerHTML = lines.join('<br>');
  }

  placeLabels() {
    for (const kind of ['arm_arm', 'arm_wall']) {
      const lab = this.labels[kind];
      const c = this.closestNow && this.closestNow[kind];
      if (!c) {
        lab.style.display = 'none';
        continue;
      }
      const mid = c.a.clone().add(c.b).multiplyScalar(0.5).project(this.camera);
      if (mid.z < -1 || mid.z > 1 || Math.abs(mid.x) > 1.2 || Math.abs(mid.y) > 1.2) {
        lab.style.display = 'none';
        continue;
      }
      lab.style.display = '';
      lab.style.left = `${((mid.x + 1) / 2) * this.w}px`;
      lab.style.top = `${((1 - mid.y) / 2) * this.h}px`;
      lab.textContent = `${kind === 'arm_arm' ? 'arm\u2013arm' : 'arm\u2013wall'} ${fmt(c.dist, 3)} m`;
    }
  }

  /** Sets the replay time, held to the run's span [first step, last step]. */
  setTime(t) {
    this.pause();
    const times = this.d.times;
    this.t = this.n ? Math.min(times[this.n - 1], Math.max(times[0], Number.isFinite(t) ? t : times[0])) : 0;
    this.apply();
    this.renderNow();
  }

  play() {
    if (this.n <= 1) return;
    const end = this.d.times[this.n - 1];
    if (this.t >= end) this.t = this.d.times[0];
    this.playing = true;
    this.playBtn.textContent = 'Pause';
    this.last = null;
    this.requestRender();
  }

  pause() {
    this.playing = false;
    this.playBtn.textContent = 'Play';
  }

  requestRender() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame((now) => this.frame(now));
  }

  frame(now) {
    this.pending = false;
    if (this.playing) {
      if (this.last !== null) {
        const end = this.d.times[this.n - 1];
        this.t = Math.min(end, this.t + ((now - this.last) / 1000) * this.speed);
        if (this.t >= end) this.pause();
      }
      this.last = now;
      if (this.stepAt(this.t) !== this.k) this.apply();
      else if (this.faceGrid) this.faceGrid.setTime(this.t);
    }
    this.renderNow();
    if (this.playing) this.requestRender();
  }

  renderNow() {
    this.controls.update();
    this.renderer.render(this.scene, this.camera);
    this.placeLabels();
    this.renders++;
  }

  /** Rendered canvas pixels near the palette colour `name` (see palette.js). */
  pixelsOf(name) {
    const i = P.NAMES.indexOf(name);
    if (i < 0) throw new Error(`pixelsOf: no palette colour ${JSON.stringify(name)}; one of ${P.NAMES.join(', ')}`);
    if (this.countsAt !== this.renders) {
      const gl = this.renderer.getContext();
      const w = gl.drawingBufferWidth;
      const h = gl.drawingBufferHeight;
      const px = new Uint8Array(w * h * 4);
      gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
      this.classify = this.classify || P.classifier();
      const counts = new Array(P.NAMES.length).fill(0);
      for (let p = 0; p < px.length; p += 4) {
        const c = this.classify(px[p], px[p + 1], px[p + 2]);
        if (c >= 0) counts[c]++;
      }
      this.counts = counts;
      this.countsAt = this.renders;
    }
    return this.counts[i];
  }
}

function escapeHtml(s) {
  return String(s).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' })[c]);
}

/** Reads `#t=12.5&view=front` from the URL. */
function hashParams() {
  const out = {};
  for (const part of (window.location.hash || '').replace(/^#/, '').split('&')) {
    const [k, v] = part.split('=');
    if (k) out[decodeURIComponent(k)] = decodeURIComponent(v ?? '');
  }
  return out;
}

function applyHash(r) {
  const h = hashParams();
  if (h.view !== undefined) r.setView(h.view);
  if (h.t !== undefined && h.t !== '' && Number.isFinite(Number(h.t))) r.setTime(Number(h.t));
  else if (h.view !== undefined) r.renderNow();
}

/**
 * Starts the replay in `container` (an element) for `data` (the parsed replay JSON).
 * Sets window.dacrReplay (the test interface) and, once the first frame is drawn,
 * window.dacrReplayReady = true.
 */
export function start(container, data) {
  const r = new Replay(container, data);
  r.renderNow();
  applyHash(r);
  window.addEventListener('hashchange', () => applyHash(r));
  const api = {
    setTime: (t) => r.setTime(Number(t)),
    time: () => r.t,
    step: () => r.k,
    renderNow: () => r.renderNow(),
    pixelsOf: (name) => r.pixelsOf(name),
    setView: (name) => {
      r.setView(name);
      r.renderNow();
    },
    play: () => r.play(),
    pause: () => r.pause(),
  };
  window.dacrReplay = api;
  window.dacrReplayReady = true;
  return api;
}

/**
 * The replay's data document from the page: the text of <script id="dacr-replay">, either
 * JSON (type="application/json") or the JSON gzipped and in base64
 * (type="application/gzip", data-encoding="base64"; FORMAT.md, "Embedding").
 */
export async function readData(dataId = 'dacr-replay') {
  const script = document.getElementById(dataId);
  if (!script) throw new Error(`no element #${dataId} with the replay data`);
  const type = script.getAttribute('type');
  if (type === 'application/json') return JSON.parse(script.textContent);
  if (type !== 'application/gzip' || script.dataset.encoding !== 'base64')
    throw new Error(`#${dataId} holds ${type} in ${script.dataset.encoding || 'no'} encoding (JSON, or gzip in base64, is read)`);
  const binary = atob(script.textContent.trim());
  const bytes = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; i++) bytes[i] = binary.charCodeAt(i);
  const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream('gzip'));
  return JSON.parse(await new Response(stream).text());
}

/**
 * Starts the replay the way report.html embeds it: the data in #dacr-replay (see
 * readData), the container <div id="dacr-replay-view">. Resolves to the replay's API; on
 * failure it says why in the container and rejects.
 */
export async function boot(dataId = 'dacr-replay', containerId = 'dacr-replay-view') {
  const container = document.getElementById(containerId);
  try {
    if (!container) throw new Error(`no element #${containerId} for the replay`);
    return start(container, await readData(dataId));
  } catch (e) {
    if (container) {
      container.textContent = '';
      const p = el('p', '', container, `The 3-D replay could not start: ${e.message}`);
      p.style.cssText = 'color:#a00;font:14px system-ui,sans-serif;padding:8px;border:1px solid #d99';
    }
    throw e;
  }
}

export const version = 1;
export { P as palette };
