#!/usr/bin/env bash
# fixtures.sh [OUTDIR]: the browser test on the replay fixtures of tests/fixtures/replay/,
# each inlined into a page the way report.html is (viewer/dev/make_page.sh), with
# their known collision, proximity and clear times. Default OUTDIR: out/browser.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
out=${1:-$repo/out/browser}
pages=$out/pages
mkdir -p "$pages"
for f in collision plain face failed empty; do
  "$repo/viewer/dev/make_page.sh" "$repo/tests/fixtures/replay/$f.json" "$pages/$f.html"
done
# collision.json: the drums collide from 3.66 s to 4.34 s (steps 3.75, 4, 4.25); the
# proximity episode before it is shown at 3.5 s
exec "$here/run.sh" "$out" \
  "$pages/collision.html@0:n,3.5:p:n,3.75:c,4:c,4:c:front,4.25:c:top,4.5:n:side,8:n" \
  "$pages/plain.html@0:n,0:n:front,0:n:side,0:n:top" \
  "$pages/face.html@0:n,6:n,12:n:front,12:n:side" \
  "$pages/failed.html@0:n,5.5:n" \
  "$pages/empty.html@0"
