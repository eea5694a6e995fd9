#!/usr/bin/env bash
# make_page.sh DATA.json OUT.html [BUNDLE.js]
# Inlines the replay bundle (default: dist/replay.min.js) and one replay document into
# one self-contained HTML file, the way dacr's report.html does (viewer/FORMAT.md,
# "Embedding"): the JSON with every "<" written as \u003c, the bundle verbatim.
set -euo pipefail
if [[ $# -lt 2 || $# -gt 3 ]]; then
  echo "usage: $0 DATA.json OUT.html [BUNDLE.js]" >&2
  exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
bundle=${3:-$here/../dist/replay.min.js}
node - "$here/page.html" "$1" "$2" "$bundle" <<'JS'
const fs = require('fs');
const [template, data, out, bundle] = process.argv.slice(2);
const doc = JSON.parse(fs.readFileSync(data, 'utf8')); // must be valid JSON
const json = JSON.stringify(doc).replace(/</g, '\\u003c');
const js = fs.readFileSync(bundle, 'utf8');
if (/<\/script|<script|<!--/i.test(js)) throw new Error(`${bundle} cannot be inlined: it holds </script, <script or <!--`);
const title = String(doc.title || data).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' })[c]);
let html = fs.readFileSync(template, 'utf8');
// replace with functions: no "$&" patterns from the inserted text
html = html.replace(/@DACR_TITLE@/g, () => title);
html = html.replace('@DACR_REPLAY_JSON@', () => json);
html = html.replace('@DACR_REPLAY_JS@', () => js);
fs.writeFileSync(out, html);
JS
