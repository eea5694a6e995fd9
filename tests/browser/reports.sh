#!/usr/bin/env bash
# reports.sh [OUTDIR] [DACR]: the browser test on the report.html pages dacr writes (the
# binary DACR, default: the release build, built here): scenarios/mode2.ron, scenarios/collision_synchronous_swing.ron (shot at its
# first collision, read from its summary.json and events.csv), the checked run of
# `dacr plan --section 5.2x4 --check`, and the shipped plan_5p2x4.ron (at most 3 MB,
# ready within 3 s, its head on a 1600 x 1000 screen). Each page is opened through run.sh at given times:
# no JavaScript error, no failed or outside request, every part drawn, the collision
# colour at the collision and none where nothing collides. Default OUTDIR: out/browser;
# the reports go to OUTDIR/reports/, the screenshots (report-*.png) to OUTDIR.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
out=${1:-$repo/out/browser}
work=$out/reports
mkdir -p "$work"
out=$(cd "$out" && pwd)
work=$out/reports

# the binary and its reports
cd "$repo"
if [ -n "${2:-}" ]; then
  dacr=$(cd "$(dirname "$2")" && pwd)/$(basename "$2")
else
  cargo build --release --quiet
  dacr=$repo/target/release/dacr
fi
"$dacr" scenario mode2.ron --out "$work/mode2" --quiet
"$dacr" scenario collision_synchronous_swing.ron --out "$work/collision" --quiet
rm -f "$work/plan_5p2x4.ron"
"$dacr" plan --section 5.2x4 --no-loads --out "$work/plan_5p2x4.ron" --check >"$work/plan.log"
"$dacr" scenario plan_5p2x4.ron --out "$work/plan_shipped" --quiet

# each report copied under a name of its own (the shots are named after the page);
# a copy opens as the original does, the page holding everything it needs
for run in mode2 collision plan_5p2x4 plan_shipped; do
  cp "$work/$run/report.html" "$work/report-$run.html"
done

# the collision: the replay shows step k from times[k] until the next step, so the first
# collision is drawn from the first control step at or after its start; an episode that
# holds no step's time is drawn at the step nearest its middle (viewer/FORMAT.md)
collision=$(node - "$work/collision/summary.json" "$work/collision/events.csv" <<'JS'
const fs = require('fs');
const [summaryFile, eventsFile] = process.argv.slice(2);
const summary = JSON.parse(fs.readFileSync(summaryFile, 'utf8'));
const first = summary.first_collision;
if (!first) throw new Error(`${summaryFile}: no first_collision, but the scenario collides`);
const period = summary.control_period_s;
const [header, ...rows] = fs.readFileSync(eventsFile, 'utf8').trim().split('\n');
const col = (name) => header.split(',').indexOf(name);
const episode = rows
  .map((r) => r.split(','))
  .find((r) => r[col('kind')] === 'collision' && Number(r[col('start_s')]) === first.time_s);
if (!episode) throw new Error(`${eventsFile}: no collision starting at ${first.time_s} s`);
const end = Number(episode[col('end_s')]);
let step = Math.ceil(first.time_s / period - 1e-9);
if (step * period > end + 1e-9) step = Math.round((first.time_s + end) / 2 / period);
console.log(Number((step * period).toFixed(6)));
JS
)
echo "reports.sh: the first collision starts at $(node -p "require('$work/collision/summary.json').first_collision.time_s") s, shown from t = $collision s" >&2

# mode2: the start, mid-cycle, the cut into the face, the end; the plan: its start, the
# heads' closest approach (13.1 s), its end
# the shipped plan's report (its whole cycle, rock and loads on) on a 1600 x 1000 screen:
# ready within 3 s, its head (title, answer, verdict, the replay's top) on the first
# screen; the front view frames the section
bytes=$(wc -c <"$work/plan_shipped/report.html")
if ((bytes > 3000000)); then
  echo "reports.sh: the shipped plan's report.html is $bytes bytes, more than 3 MB" >&2
  exit 1
fi
"$here/run.sh" --viewport 1600x1000 --head --open-within 3 "$out" \
  "$work/report-plan_shipped.html@0:n,1500:n:front"
exec "$here/run.sh" "$out" \
  "$work/report-mode2.html@0:n,23:n,23:n:front,35:n,45.9:n:top" \
  "$work/report-collision.html@0:n,$collision:c,$collision:c:front,12:n" \
  "$work/report-plan_5p2x4.html@0:n,13.1:n,38.5:n:front"
