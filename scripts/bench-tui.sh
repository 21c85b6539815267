#!/usr/bin/env bash
# Simulation throughput with the TUI attached against the same run headless, recording on in
# both. Each run is a fixed amount of work (chain: fixed t_end, active region off; gas: a fixed
# number of collisions); steps/s comes from the recording's end message (steps / wall time of
# the simulation thread), read by `grainline inspect --json`, so both sides use one clock.
# Runs alternate headless / TUI; the ratio is median(TUI) / median(headless). Also printed:
# the UI thread's CPU time against the simulation thread's (sampled once a second).
# Usage: scripts/bench-tui.sh [path/to/grainline] [runs]   (default target/release/grainline, 7)
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=$(realpath "${1:-target/release/grainline}")
RUNS=${2:-7}
TMP=$(mktemp -d)
S="grainline-bench-$$"
cleanup() {
  local pane
  pane=$(tmux display -p -t "$S" '#{pane_pid}' 2>/dev/null) || pane=
  if [ -n "$pane" ]; then
    pkill -TERM -P "$pane" -x grainline 2>/dev/null || true
    sleep 0.5
  fi
  tmux kill-session -t "$S" 2>/dev/null || true
  rm -rf "$TMP"
}
trap cleanup EXIT
trap 'exit 130' INT TERM HUP

rate_of() { # recording -> steps/s of the simulation thread
  "$BIN" inspect --json "$1" | python3 -c 'import json,sys; e=json.load(sys.stdin)["end"]; print(e["index"]/e["wall_s"])'
}
median() { sort -g | awk '{a[NR]=$1} END{print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }

# Both sides run in a fresh tmux session of their own (same kind of session and scheduling
# group, same 1 Hz polling), so the only difference is the TUI: headless writes JSON to a
# file, the TUI draws.
in_pane() { # command -> starts it in a fresh session; prints the grainline pid
  tmux kill-session -t "$S" 2>/dev/null || true
  tmux new-session -d -s "$S" -x 80 -y 24 "$1; echo EXIT=\$?; sleep 600"
  local pid=
  for _ in $(seq 100); do
    pid=$(pgrep -P "$(tmux display -p -t "$S" '#{pane_pid}')" -x grainline) && break
    sleep 0.05
  done
  echo "$pid"
}

# CPU seconds of the UI (main) thread and of the simulation thread, while the latter lives.
sample_threads() { # pid
  local task out=
  for task in /proc/"$1"/task/*; do
    out+="$(cat "$task/comm" 2>/dev/null) $(awk '{print ($14 + $15) / 100}' "$task/stat" 2>/dev/null)"$'\n'
  done
  grep -q '^simulation ' <<<"$out" && printf '%s' "$out" >"$TMP/threads"
  return 0
}

wait_screen() { # regex seconds
  for _ in $(seq "$2"); do
    tmux capture-pane -p -t "$S" | grep -Eq -- "$1" && return 0
    sleep 1
  done
  return 1
}

headless() { # scene out.mcap sets...
  local scene=$1 out=$2; shift 2
  local cmd="'$BIN' run '$scene'"
  for s in "$@"; do cmd+=" --set '$s'"; done
  in_pane "$cmd --headless --json --record '$out' >'$TMP/out.json' 2>/dev/null" >/dev/null
  wait_screen '^EXIT=0' 600 || { echo "FAIL: the headless run did not end well"; tmux capture-pane -p -t "$S"; exit 1; }
  tmux kill-session -t "$S"
}

tui() { # scene out.mcap sets...
  local scene=$1 out=$2; shift 2
  local cmd="'$BIN' run '$scene'"
  for s in "$@"; do cmd+=" --set '$s'"; done
  local pid
  pid=$(in_pane "$cmd --record '$out'")
  rm -f "$TMP/threads"
  for _ in $(seq 600); do
    [ -n "$pid" ] && sample_threads "$pid"
    tmux capture-pane -p -t "$S" | grep -Eq '■ finished|■ stopped|EXIT=' && break
    sleep 1
  done
  tmux capture-pane -p -t "$S" | grep -q '■ finished' || {
    echo "FAIL: the TUI run did not finish"; tmux capture-pane -p -t "$S"; exit 1
  }
  awk '$1 == "grainline" {u = $2} $1 == "simulation" {s = $2} END {if (s > 0) print u / s}' \
    "$TMP/threads" >>"$TMP/ui_share" 2>/dev/null || true
  tmux send-keys -t "$S" q
  wait_screen '^EXIT=' 20 || true
  tmux kill-session -t "$S"
}

bench() { # name scene sets...
  local name=$1 scene=$2; shift 2
  local h=() t=()
  rm -f "$TMP/ui_share"
  for i in $(seq "$RUNS"); do
    headless "$scene" "$TMP/h$i.mcap" "$@"
    h+=("$(rate_of "$TMP/h$i.mcap")")
    tui "$scene" "$TMP/t$i.mcap" "$@"
    t+=("$(rate_of "$TMP/t$i.mcap")")
    rm -f "$TMP/h$i.mcap" "$TMP/t$i.mcap"
  done
  local mh mt
  mh=$(printf '%s\n' "${h[@]}" | median)
  mt=$(printf '%s\n' "${t[@]}" | median)
  printf '%-6s headless %s\n       tui      %s\n' "$name" "${h[*]}" "${t[*]}"
  printf '%-6s median steps/s: headless %.4g, tui %.4g, tui/headless = %.3f\n' \
    "$name" "$mh" "$mt" "$(echo "$mt / $mh" | bc -l)"
  printf '%-6s UI thread CPU time / simulation thread CPU time (median): %.4f\n' \
    "$name" "$(median <"$TMP/ui_share")"
}

echo "load before: $(uptime)"
echo "frame cap: ${GRAINLINE_FPS:-15} fps; $RUNS runs each, alternating; recording on in both"
bench chain chain-sonic-b1e-5 chain.grains=1000 integrator.active_region=false run.t_end=120
bench gas gas-m-3-6 run.collisions=3000000
echo "load after:  $(uptime)"
