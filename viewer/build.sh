#!/usr/bin/env bash
# Rebuilds dist/replay.min.js, the one file report.html inlines, from src/ and the
# pinned three.js. Needs node and npm (and the npm registry for `npm ci`); nothing
# else in the project does.
set -euo pipefail
cd "$(dirname "$0")"

npm ci --no-audit --no-fund
# the palette must stay unambiguous for pixelsOf()
node --test test/

three_version=$(node -p "require('./node_modules/three/package.json').version")
esbuild_version=$(node -p "require('./node_modules/esbuild/package.json').version")
mkdir -p dist
cp node_modules/three/LICENSE dist/LICENSE-three.txt

# The header names three.js's version and carries its licence in full, so every
# report that inlines the bundle carries it too.
banner="/*! dacr replay viewer (viewer/src, MIT). Bundles three.js ${three_version}
 * (https://threejs.org, npm package three@${three_version}) under the MIT licence:
$(sed 's/^/ * /; s/ *$//' node_modules/three/LICENSE)
 * Built with esbuild ${esbuild_version}. */"

node_modules/.bin/esbuild src/replay.js \
  --bundle --minify --format=iife --global-name=DacrReplay --target=es2020 \
  --legal-comments=none --charset=utf8 "--banner:js=${banner}" \
  --outfile=dist/replay.min.js --log-level=warning

# report.html puts the bundle inside a <script> element: it must not end or
# re-open one.
if grep -qiE '</script|<script|<!--' dist/replay.min.js; then
  echo "build.sh: dist/replay.min.js contains </script, <script or <!--; it cannot be inlined" >&2
  exit 1
fi
bytes=$(wc -c < dist/replay.min.js)
gz=$(gzip -9 -c dist/replay.min.js | wc -c)
echo "dist/replay.min.js: ${bytes} bytes (${gz} gzipped), three ${three_version}"
