// Opens dacr report pages in headless Chromium and checks the 3-D replay.
// Usage (normally through run.sh): node check.mjs [options] OUTDIR PAGE[@SHOTS]...
// See run.sh for the shot syntax and the checks.

import { mkdtempSync, rmSync, existsSync, mkdirSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { basename, join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';
import { chromium } from 'playwright-core';

const VIEWS = ['3d', 'front', 'side', 'top'];
const FLAGS = [
  '--no-sandbox',
  '--disable-gpu',
  '--use-gl=swiftshader',
  '--enable-unsafe-swiftshader',
  '--disable-background-networking',
  '--disable-component-update',
  '--no-first-run',
  '--disable-sync',
];

function usage(msg) {
  if (msg) console.error(`check.mjs: ${msg}`);
  console.error('usage: tests/browser/run.sh [--min-pixels N] [--measure] [--timeout S] [--viewport WxH] [--open-within S] [--head] OUTDIR PAGE[@TIME[:c|:n|:p][:VIEW],...]...');
  process.exit(2);
}

function parseArgs(argv) {
  const opts = {
    minPixels: 150,
    measure: false,
    timeout: 60,
    viewport: { width: 1280, height: 900 },
    openWithin: null,
    head: false,
    chromium: process.env.CHROMIUM || '/usr/bin/chromium',
  };
  const rest = [];
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a === '--min-pixels') opts.minPixels = Number(argv[++i]);
    else if (a === '--measure') opts.measure = true;
    else if (a === '--timeout') opts.timeout = Number(argv[++i]);
    else if (a === '--open-within') opts.openWithin = Number(argv[++i]);
    else if (a === '--head') opts.head = true;
    else if (a === '--viewport') {
      const m = /^(\d+)x(\d+)$/.exec(argv[++i] || '');
      if (!m) usage('--viewport takes WIDTHxHEIGHT, as 1600x1000');
      opts.viewport = { width: Number(m[1]), height: Number(m[2]) };
    }
    else if (a === '-h' || a === '--help') usage();
    else if (a.startsWith('--')) usage(`unknown option ${a}`);
    else rest.push(a);
  }
  if (!Number.isFinite(opts.minPixels) || opts.minPixels < 0) usage('--min-pixels takes a number');
  if (opts.openWithin !== null && !(opts.openWithin > 0)) usage('--open-within takes a number of seconds');
  if (rest.length < 2) usage('an output folder and at least one page are needed');
  const [out, ...specs] = rest;
  const pages = specs.map((spec) => {
    // the last "@" splits the page from its shots, so a path may hold "@" itself
    const at = spec.lastIndexOf('@');
    const path = at > 0 && !existsSync(spec) ? spec.slice(0, at) : spec;
    const shotText = path === spec ? '0' : spec.slice(at + 1);
    if (!existsSync(path)) usage(`no page ${path}`);
    const shots = shotText.split(',').map((s) => {
      const parts = s.split(':');
      const t = Number(parts[0]);
      if (parts[0] === '' || !Number.isFinite(t)) usage(`${spec}: "${s}" does not start with a time`);
      const shot = { t, text: parts[0], mark: null, view: null };
      for (const p of parts.slice(1)) {
        if (p === 'c' || p === 'n' || p === 'p') shot.mark = p;
        else if (VIEWS.includes(p)) shot.view = p;
        else usage(`${spec}: "${p}" in "${s}" is neither c, n, p nor a view (${VIEWS.join(', ')})`);
      }
      return shot;
    });
    return { path: resolve(path), name: basename(path), shots };
  });
  return { opts, out: resolve(out), pages };
}

async function shoot(context, page, shot, opts, out) {
  const failures = [];
  const where = `${page.name} t=${shot.text}${shot.view ? ` view=${shot.view}` : ''}`;
  const fail = (check) => failures.push(`FAIL ${where}: ${check}`);
  const tab = await context.newPage();
  tab.on('console', (m) => {
    if (m.type() === 'error') fail(`console error: ${m.text()}`);
  });
  tab.on('pageerror', (e) => fail(`page error: ${e.message}`));
  tab.on('request', (r) => {
    if (!/^(file|data|blob):/.test(r.url())) fail(`request to ${r.url()} (only file:, data: and blob: are allowed)`);
  });
  tab.on('requestfailed', (r) => fail(`request failed: ${r.url()} (${r.failure()?.errorText ?? 'unknown'})`));
  tab.on('websocket', (w) => fail(`websocket to ${w.url()}`));

  const hash = `#t=${encodeURIComponent(shot.text)}${shot.view ? `&view=${shot.view}` : ''}`;
  const url = pathToFileURL(page.path).href + hash;
  const t0 = Date.now();
  let info = null;
  try {
    // stop waiting for the replay as soon as the page throws
    const threw = new Promise((_, reject) => tab.once('pageerror', () => reject(new Error('the page threw before dacrReplayReady'))));
    threw.catch(() => {});
    await Promise.race([tab.goto(url, { waitUntil: 'load', timeout: opts.timeout * 1000 }), threw]);
    await Promise.race([tab.waitForFunction(() => window.dacrReplayReady === true, null, { timeout: opts.timeout * 1000 }), threw]);
    const readyMs = Date.now() - t0;
    info = await tab.evaluate(async () => {
      const r = window.dacrReplay;
      const data = await window.DacrReplay.readData();
      r.renderNow();
      const names = ['left', 'right', 'platform', 'drum', 'collision', 'proximity', 'laneway', 'face'];
      const counts = Object.fromEntries(names.map((n) => [n, r.pixelsOf(n)]));
      const groups = [...new Set((data.links || []).filter((l) => (l.shapes || []).length).map((l) => l.group))];
      const drums = (data.links || []).some((l) => (l.shapes || []).some((s) => s.drum));
      const canvas = document.querySelector('#dacr-replay-view canvas');
      return {
        time: r.time(),
        counts,
        groups,
        drums,
        steps: (data.times || []).length,
        span: (data.times || []).length ? [data.times[0], data.times[data.times.length - 1]] : [0, 0],
        laneway: !!data.laneway,
        face: !!data.face,
        canvas: canvas ? [canvas.width, canvas.height] : null,
      };
    });
    info.readyMs = readyMs;
    if (opts.openWithin !== null && readyMs > opts.openWithin * 1000)
      fail(`the replay was ready ${readyMs} ms after the page was asked for, more than ${opts.openWithin} s`);
    if (opts.head) for (const f of await headChecks(tab, opts.viewport)) fail(f);
    const min = opts.minPixels;
    if (!info.canvas || info.canvas[0] < 100 || info.canvas[1] < 100) fail(`no replay canvas of a usable size (${info.canvas})`);
    if (Math.abs(info.time - shot.t) > 1e-9)
      fail(`#t=${shot.text} gave replay time ${info.time} (the run spans ${info.span.join(' to ')} s)`);
    if (info.steps > 0) {
      for (const g of info.groups) if (!(info.counts[g] > min)) fail(`pixelsOf('${g}') = ${info.counts[g]}, expected > ${min} (the ${g} links drawn)`);
      if (info.drums && !(info.counts.drum + info.counts.collision + info.counts.proximity > min))
        fail(`pixelsOf('drum') = ${info.counts.drum}, expected > ${min} (the drums drawn)`);
    }
    if (info.laneway && !(info.counts.laneway > min)) fail(`pixelsOf('laneway') = ${info.counts.laneway}, expected > ${min} (the laneway drawn)`);
    if (info.face && (shot.view === null || shot.view === '3d' || shot.view === 'front') && !(info.counts.face > min))
      fail(`pixelsOf('face') = ${info.counts.face}, expected > ${min} (the face drawn)`);
    if (shot.mark === 'c' && !(info.counts.collision > min))
      fail(`pixelsOf('collision') = ${info.counts.collision}, expected > ${min} at a collision time`);
    if (shot.mark === 'p' && !(info.counts.proximity > min))
      fail(`pixelsOf('proximity') = ${info.counts.proximity}, expected > ${min} at a proximity time`);
    if (shot.mark === 'n' && info.counts.collision !== 0)
      fail(`pixelsOf('collision') = ${info.counts.collision}, expected 0 at a time without collision`);
    const png = join(out, `${page.name.replace(/\.html?$/, '')}@${shot.text}${shot.view ? `-${shot.view}` : ''}.png`);
    await tab.screenshot({ path: png });
    info.png = png;
    if (opts.measure) info.measure = await measure(tab);
  } catch (e) {
    fail(e.message.split('\n')[0]);
  }
  await tab.close();
  return { where, failures, info };
}

/**
 * The report's head on the first screen: the title, the answer (each figure beside its
 * limit), the verdict and the top of the replay lie inside the window without scrolling,
 * in type of at least 13 px, and no figure of the answer is cut off or overlaps another.
 */
async function headChecks(tab, viewport) {
  return tab.evaluate(({ height }) => {
    const fails = [];
    window.scrollTo(0, 0);
    const parts = [
      ['the title', document.querySelector('h1')],
      ['the answer', document.querySelector('.answer')],
      ['the verdict', document.querySelector('p.pass, p.fail')],
      ['the replay', document.querySelector('#dacr-replay-view canvas')],
    ];
    for (const [name, e] of parts) {
      if (!e) {
        fails.push(`the report has no ${name}`);
        continue;
      }
      const box = e.getBoundingClientRect();
      const bottom = name === 'the replay' ? box.top + 200 : box.bottom;
      if (bottom > height) fails.push(`${name} ends at ${Math.round(bottom)} px, below the first screen of ${height} px`);
    }
    const tiles = [...document.querySelectorAll('.answer .tile')];
    if (tiles.length < 3) fails.push(`the answer has ${tiles.length} figures`);
    for (const t of tiles) {
      const size = parseFloat(getComputedStyle(t).fontSize);
      if (size < 13) fails.push(`"${t.textContent}" is set in ${size} px type`);
      if (t.scrollWidth > t.clientWidth + 1) fails.push(`"${t.textContent}" is cut off`);
    }
    for (let i = 0; i < tiles.length; i++)
      for (let j = i + 1; j < tiles.length; j++) {
        const a = tiles[i].getBoundingClientRect();
        const b = tiles[j].getBoundingClientRect();
        if (a.left < b.right - 1 && b.left < a.right - 1 && a.top < b.bottom - 1 && b.top < a.bottom - 1)
          fails.push(`"${tiles[i].textContent}" overlaps "${tiles[j].textContent}"`);
      }
    return fails;
  }, viewport);
}

/** Renders every step once and a few frames at one step; times in ms. */
async function measure(tab) {
  return tab.evaluate(async () => {
    const r = window.dacrReplay;
    const data = await window.DacrReplay.readData();
    const times = data.times || [];
    const gl = document.querySelector('#dacr-replay-view canvas').getContext('webgl2');
    const px = new Uint8Array(4);
    const sync = () => gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px); // wait for the GPU
    r.setTime(times[0] ?? 0);
    sync();
    let t0 = performance.now();
    for (const t of times) {
      r.setTime(t);
      sync();
    }
    const allSteps = performance.now() - t0;
    // backwards: the face is rebuilt from the start at every step
    t0 = performance.now();
    for (let i = times.length - 1; i >= 0; i -= Math.max(1, Math.floor(times.length / 50))) {
      r.setTime(times[i]);
      sync();
    }
    const back = performance.now() - t0;
    const backN = Math.ceil(times.length / Math.max(1, Math.floor(times.length / 50)));
    t0 = performance.now();
    for (let i = 0; i < 20; i++) {
      r.renderNow();
      sync();
    }
    const frame = (performance.now() - t0) / 20;
    t0 = performance.now();
    r.pixelsOf('left');
    const pixels = performance.now() - t0;
    return { steps: times.length, perStepMs: allSteps / Math.max(1, times.length), backStepMs: back / backN, frameMs: frame, pixelsOfMs: pixels };
  });
}

async function main() {
  const { opts, out, pages } = parseArgs(process.argv.slice(2));
  if (!existsSync(opts.chromium)) usage(`no Chromium at ${opts.chromium} (run.sh installs Debian's)`);
  mkdirSync(out, { recursive: true });
  const profile = mkdtempSync(join(tmpdir(), 'dacr-chromium-'));
  let context;
  const all = [];
  try {
    context = await chromium.launchPersistentContext(profile, {
      executablePath: opts.chromium,
      headless: true,
      args: FLAGS,
      viewport: opts.viewport,
      deviceScaleFactor: 1,
    });
    // nothing may leave the machine: refuse anything that is not a local file or inline data
    await context.route(/^(?!file:|data:|blob:)/, (route) => route.abort('blockedbyclient'));
    for (const page of pages)
      for (const shot of page.shots) {
        const r = await shoot(context, page, shot, opts, out);
        all.push(r);
        if (r.info && r.info.counts) {
          const c = Object.entries(r.info.counts)
            .map(([k, v]) => `${k} ${v}`)
            .join(', ');
          console.log(`${r.failures.length ? 'fail' : 'ok  '} ${r.where}: ready in ${r.info.readyMs} ms; pixels: ${c}`);
          if (r.info.measure) console.log(`     measure: ${JSON.stringify(r.info.measure, (k, v) => (typeof v === 'number' ? Math.round(v * 100) / 100 : v))}`);
        }
        for (const f of r.failures) console.error(f);
      }
  } finally {
    if (context) await context.close();
    rmSync(profile, { recursive: true, force: true });
  }
  const failed = all.filter((r) => r.failures.length);
  console.log(`${all.length - failed.length} of ${all.length} shots passed; screenshots in ${out}`);
  process.exit(failed.length ? 1 : 0);
}

main().catch((e) => {
  console.error(`check.mjs: ${e.stack || e}`);
  process.exit(1);
});
