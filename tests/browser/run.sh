#!/usr/bin/env bash
# Browser test of dacr's report.html replay, in headless Chromium.
#
#   tests/browser/run.sh [--min-pixels N] [--measure] [--timeout S] [--viewport WxH]
#                        [--open-within S] [--head] OUTDIR PAGE[@SHOTS] ...
#
# PAGE is a self-contained report (or viewer/dev/page.html made by make_page.sh).
# SHOTS is a comma-separated list; each shot is TIME[:MARK][:VIEW]:
#   TIME  replay time in s, loaded as PAGE#t=TIME (default: one shot at 0)
#   MARK  c  a collision time: pixelsOf('collision') > N
#         n  a time without collision: pixelsOf('collision') == 0
#         p  a proximity time: pixelsOf('proximity') > N
#   VIEW  front | side | top | 3d, loaded as #t=TIME&view=VIEW
# For every shot: no console error, page error, failed request, or request other than
# file:, data: or blob:; window.dacrReplayReady within S seconds (default 60); the
# replay time equal to TIME; more than N pixels (default 150) of each link group the
# data has (left, right, platform), of the drums, of the laneway when it has one, and
# of the face when it has one (3d and front views); and the MARK check. A screenshot
# PAGE-NAME@TIME[-VIEW].png goes to OUTDIR. --measure also times stepping through the run.
# --viewport sets the window (default 1280x900); --open-within fails a shot whose replay
# is not ready S seconds after the page was asked for; --head fails a report whose title,
# answer (.answer), verdict or the replay's top lies below the first screen, or whose
# answer tiles are cut off, overlap or are set under 13 px.
# Exits 1 naming the page, the time and the check that failed; 2 on a usage error.
#
# Installs Debian's chromium with apt-get when /usr/bin/chromium is missing (as root,
# as on a fresh CI machine), and playwright-core with npm ci. CHROMIUM=path overrides.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)

chromium=${CHROMIUM:-/usr/bin/chromium}
if [[ ! -x $chromium ]]; then
  if [[ -n ${CHROMIUM:-} ]]; then
    echo "run.sh: CHROMIUM=$chromium is not an executable" >&2
    exit 2
  fi
  sudo=""
  if [[ $(id -u) -ne 0 ]]; then
    if command -v sudo >/dev/null; then sudo="sudo"; else
      echo "run.sh: /usr/bin/chromium is missing and installing it needs root (apt-get install chromium)" >&2
      exit 2
    fi
  fi
  echo "run.sh: installing Debian's chromium" >&2
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
fi

(cd "$here" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
CHROMIUM=$chromium exec node "$here/check.mjs" "$@"
