#!/usr/bin/env bash
# Scaling of the user paths → docs/scaling.svg and the README table (printed; also
# OUT/scaling.md and OUT/scaling.json): wall time per step (chain) and per event (gas)
# against N, and the last tenth of one long run against its first, for `grainline run`
# headless (recording off, every step recorded) and with the TUI attached (tmux 80x24, pace
# max, recording off). What each curve should be is in scripts/scaling.py.
# Usage: scripts/scaling.sh [path/to/grainline]   REPS=3 for medians; QUICK=1 for a short
# check; GAS_LONG sets the collisions of the long gas run (default 1e8).
# Needs tmux; installs matplotlib into a venv in the cargo target dir. ~15 min on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
TARGET=${CARGO_TARGET_DIR:-target}
[ -n "${1:-}" ] || cargo build --release -q
BIN=$(realpath "${1:-$TARGET/release/grainline}")
VENV="$TARGET/venv-plot"
[ -x "$VENV/bin/python" ] || python3 -m venv "$VENV"
"$VENV/bin/python" -c 'import matplotlib' 2>/dev/null || "$VENV/bin/pip" install -q matplotlib
OUT=$(mktemp -d)
echo "load before: $(uptime)"
"$VENV/bin/python" scripts/scaling.py "$BIN" "$OUT" docs/scaling.svg
echo "load after:  $(uptime)"
echo "data: $OUT/scaling.json"
