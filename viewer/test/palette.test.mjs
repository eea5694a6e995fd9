// The palette's colours must stay apart under the scene's lighting, so that pixelsOf()
// counts are unambiguous. Run: node --test viewer/test/ (build.sh does).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import * as P from '../src/palette.js';

const fam = P.families();
const classify = P.classifier();

test('every shade a palette colour renders as is classified as that colour', () => {
  for (const name of P.NAMES)
    for (const c of fam[name]) assert.equal(P.NAMES[classify(...c)], name, `${name} shade ${c}`);
});

test('any two palette colours are more than twice the tolerance apart at every lighting', () => {
  for (let i = 0; i < P.NAMES.length; i++)
    for (let j = i + 1; j < P.NAMES.length; j++) {
      const d = P.separation(fam[P.NAMES[i]], fam[P.NAMES[j]]);
      assert.ok(d > 2 * P.TOLERANCE, `${P.NAMES[i]} and ${P.NAMES[j]} only ${d.toFixed(1)} apart`);
    }
});

test('the background, grid, paths, markers and segments are no palette colour', () => {
  for (const [name, c] of Object.entries(P.OTHER)) {
    assert.equal(classify(...c), -1, `${name} ${c} counted as ${P.NAMES[classify(...c)]}`);
    for (const n of P.NAMES) assert.ok(P.separation([c], fam[n]) > P.TOLERANCE + 4, `${name} close to ${n}`);
  }
});

test('antialiased blends of colours drawn without a collision are never counted as collision', () => {
  // what an edge pixel between any two such colours can look like
  const colours = [...Object.values(P.OTHER)];
  for (const n of P.NAMES) if (n !== 'collision') colours.push(...fam[n]);
  let blends = 0;
  for (const a of colours)
    for (const b of colours)
      for (const s of [0.125, 0.25, 0.375, 0.5]) {
        const c = a.map((v, i) => Math.round(v + (b[i] - v) * s));
        assert.notEqual(P.NAMES[classify(...c)], 'collision', `blend of ${a} and ${b} at ${s}: ${c}`);
        blends++;
      }
  assert.ok(blends > 10000);
});

test('lighting: the lit factor spans ambient to one, never clipping a channel', () => {
  for (const name of P.NAMES) {
    const top = P.lit(P.COLOURS[name], 1);
    assert.deepEqual(top, P.COLOURS[name].map(Math.round));
    assert.ok(P.AMBIENT > 0 && P.AMBIENT < 1);
  }
});
