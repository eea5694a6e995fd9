// The replay's colours, and how a rendered pixel is told back to one of them.
//
// No three.js here, so the classifier can be tested under plain node
// (viewer/test/palette.test.mjs) and used by the page's pixelsOf().
//
// Lighting model the scene is built to (see replay.js): lit materials are
// MeshLambertMaterial under an ambient light of AMBIENT*PI and one directional
// light of (1 - AMBIENT)*PI, so a surface's linear colour is k * colour with k in
// [AMBIENT, 1], never clipped. Edge lines are drawn at k = EDGE. Blending and
// antialiasing happen on the sRGB values written to the canvas.

export const AMBIENT = 0.5;
export const EDGE = 0.5;
/** How far (Euclidean, sRGB 0-255) a pixel may lie from a colour's family and still count. */
export const TOLERANCE = 18;

export const BACKGROUND = [240, 242, 245];
export const LANEWAY_OPACITY = 0.45;

/** Palette colours, sRGB 0-255. */
export const COLOURS = {
  left: [47, 111, 224],
  right: [44, 160, 64],
  platform: [140, 140, 140],
  drum: [160, 70, 200],
  collision: [230, 30, 36],
  proximity: [255, 150, 20],
  laneway: [170, 120, 60],
  face: [31, 158, 154], // uncut rock face; deeper cuts run towards FACE_DEEP
};
export const FACE_DEEP = [120,230,220];
export const LANEWAY_EDGE = [110, 80, 45];

/** Colours drawn that are none of the palette's (must stay unclassified). */
export const OTHER = {
  background: BACKGROUND,
  grid: [205, 212, 222],
  pathLeft: [130, 170, 250],
  pathRight: [130, 215, 140],
  markerLeft: [10, 40, 120],
  markerRight: [10, 80, 25],
  armArm: [20, 20, 20],
  armWall: [90, 50, 110],
};

export const NAMES = Object.keys(COLOURS);

// sRGB transfer functions, as three.js uses them
export function toLinear(c) {
  return c < 0.04045 ? c * 0.0773993808 : Math.pow(c * 0.9478672986 + 0.0521327014, 2.4);
}
export function toSRGB(c) {
  return c < 0.0031308 ? c * 12.92 : 1.055 * Math.pow(c, 0.41666) - 0.055;
}

/** The sRGB colour (0-255) of colour `c` (sRGB 0-255) lit with factor k (linear). */
export function lit(c, k) {
  return c.map((v) => Math.round(255 * toSRGB(k * toLinear(v / 255))));
}

/** The sRGB colour s (0..1) of the way along the face's depth ramp (mixed in sRGB). */
export function faceRamp(s) {
  const a = COLOURS.face;
  return a.map((v, i) => v + (FACE_DEEP[i] - v) * s);
}

function over(fg, alpha, bg) {
  return fg.map((v, i) => Math.round(alpha * v + (1 - alpha) * bg[i]));
}

const K_STEPS = 12;
function ks() {
  const out = [];
  for (let i = 0; i <= K_STEPS; i++) out.push(AMBIENT + ((1 - AMBIENT) * i) / K_STEPS);
  if (!out.includes(EDGE)) out.push(EDGE);
  return out;
}

/** Every palette name's sample colours (sRGB 0-255): the family of shades it renders as. */
export function families() {
  const f = {};
  for (const name of NAMES) {
    const c = COLOURS[name];
    if (name === 'laneway') {
      f[name] = ks().map((k) => over(lit(c, k), LANEWAY_OPACITY, BACKGROUND));
      f[name].push(LANEWAY_EDGE);
    } else if (name === 'face') {
      f[name] = [];
      for (let s = 0; s <= 1.0001; s += 0.125) for (const k of ks()) f[name].push(lit(faceRamp(s), k));
    } else {
      f[name] = ks().map((k) => lit(c, k));
    }
  }
  return f;
}

/**
 * A classifier: (r, g, b) -> palette index (into NAMES) or -1. The nearest sample wins,
 * if within TOLERANCE. Results are memoised per 24-bit colour.
 */
export function classifier() {
  const fam = families();
  const samples = [];
  NAMES.forEach((name, i) => fam[name].forEach((c) => samples.push([c[0], c[1], c[2], i])));
  const memo = new Int8Array(1 << 24).fill(-2);
  const tol2 = TOLERANCE * TOLERANCE;
  return function classify(r, g, b) {
    const key = (r << 16) | (g << 8) | b;
    const m = memo[key];
    if (m !== -2) return m;
    let best = -1;
    let bestD = tol2;
    for (let s = 0; s < samples.length; s++) {
      const c = samples[s];
      const dr = r - c[0];
      const dg = g - c[1];
      const db = b - c[2];
      const d = dr * dr + dg * dg + db * db;
      if (d <= bestD) {
        bestD = d;
        best = c[3];
      }
    }
    memo[key] = best;
    return best;
  };
}

/** Smallest distance between two families' samples (for the tests). */
export function separation(a, b) {
  let best = Infinity;
  for (const p of a)
    for (const q of b) best = Math.min(best, Math.hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]));
  return best;
}

/** A palette colour as a CSS string. */
export function css(c) {
  return `rgb(${c.map((v) => Math.round(v)).join(',')})`;
}
