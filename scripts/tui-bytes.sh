#!/usr/bin/env bash
# Bytes the TUI writes to the terminal per second while a run is live, at the default frame
# rate, measured under tmux: the binary runs inside `script`, which logs every byte written
# to the pty. Compared with what a 1 Mbit/s SSH link carries (125 000 bytes/s). Runs in a
# scratch directory (its recordings are removed).
# Usage: scripts/tui-bytes.sh [path/to/grainline] [seconds]   (GRAINLINE_FPS changes the rate)
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=$(realpath "${1:-target/release/grainline}")
SECS=${2:-10}
TMP=$(mktemp -d)
S="grainline-bytes-$$"
# Closing the session hangs up the pane: the TUI stops its run, finishes its recording (in
# the scratch directory) and exits.
trap 'tmux kill-session -t "$S" 2>/dev/null || true; sleep 0.5; rm -rf "$TMP"' EXIT
trap 'exit 130' INT TERM HUP
keys() { tmux send-keys -t "$S" "$@"; }
typed() { tmux send-keys -t "$S" -l "$1"; }
wait_for() {
  for _ in $(seq 200); do tmux capture-pane -p -t "$S" | grep -Eq -- "$1" && return 0; sleep 0.1; done
  echo "FAIL: never saw /$1/"; tmux capture-pane -p -t "$S"; exit 1
}
size() { stat -c %s "$TMP/typescript"; }

measure() { # name W H preset sets...
  local name=$1 w=$2 h=$3 preset=$4; shift 4
  tmux kill-session -t "$S" 2>/dev/null || true
  rm -f "$TMP/typescript"
  tmux new-session -d -s "$S" -c "$TMP" -x "$w" -y "$h" "script -q -f -c '$BIN' '$TMP/typescript'; sleep 600"
  wait_for 'choose a scene'
  keys o; typed "$preset"; keys Enter; keys e
  for s in "$@"; do keys :; typed "$s"; keys Enter; done
  wait_for 'scene is valid'; keys r; wait_for '▶ running'
  sleep 2 # past the first full draw
  local b0 b1; b0=$(size); sleep "$SECS"; b1=$(size)
  tmux capture-pane -p -t "$S" | grep -q '▶ running' || { echo "FAIL: $name run ended during the measurement"; exit 1; }
  keys q; sleep 1
  local rate=$(((b1 - b0) / SECS))
  printf '%-22s %4sx%-3s %8d bytes/s  %5.1f%% of 1 Mbit/s\n' "$name" "$w" "$h" "$rate" "$(echo "$rate / 1250" | bc -l)"
}

echo "frame cap: ${GRAINLINE_FPS:-15} fps; $SECS s per measurement"
measure chain-live 80 24 chain-sonic-b1e-5 chain.grains=3000 run.t_end=1e5
measure gas-live 80 24 gas-m-3-6 run.t_end=1e7
measure chain-live-large 200 50 chain-sonic-b1e-5 chain.grains=3000 run.t_end=1e5
measure gas-live-large 200 50 gas-m-3-6 run.t_end=1e7
