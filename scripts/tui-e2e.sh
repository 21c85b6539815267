#!/usr/bin/env bash
# End-to-end test of the TUI: drives the real binary inside tmux (send-keys / capture-pane).
# Opens the picker, edits and starts a chain preset, watches the pulse position advance,
# pauses, single-steps, changes a parameter (speed cap, then B̃ with a restart), quits, and
# checks the terminal came back (alternate screen off, same stty settings) and that the
# recording, if this build records, verifies.
# Usage: scripts/tui-e2e.sh [path/to/grainline]   (default target/release/grainline)
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=$(realpath "${1:-target/release/grainline}")
TMP=$(mktemp -d)
S="grainline-e2e-$$"
trap 'tmux kill-session -t "$S" 2>/dev/null || true; rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*"; echo "--- screen:"; tmux capture-pane -p -t "$S" || true; exit 1; }
screen() { tmux capture-pane -p -t "$S"; }
# wait_for REGEX [seconds]: until the screen matches.
wait_for() {
  local re=$1 n=$((${2:-10} * 10))
  for _ in $(seq "$n"); do screen | grep -Eq -- "$re" && return 0; sleep 0.1; done
  fail "screen never showed /$re/"
}
keys() { tmux send-keys -t "$S" "$@"; }
typed() { tmux send-keys -t "$S" -l "$1"; }
field() { screen | sed -n "s/.*$1 *\([0-9][0-9.e+-]*\).*/\1/p" | head -1; }
step_no() { screen | sed -n 's/.* step \([0-9]*\) .*/\1/p' | head -1; }
passed=0
ok() { echo "ok: $*"; passed=$((passed + 1)); }

touch "$TMP/start"
tmux new-session -d -s "$S" -x 80 -y 24 \
  "cd '$PWD'; stty -a > '$TMP/stty.before'; '$BIN'; echo \"EXIT=\$?\"; stty -a > '$TMP/stty.after'; sleep 600"

wait_for 'choose a scene'
[ "$(tmux display -p -t "$S" '#{alternate_on}')" = 1 ] || fail "the TUI is not on the alternate screen"
ok "picker opens on the alternate screen"

# Pick the chain preset by name, edit it (more grains, longer run) in the form.
keys o; typed chain-sonic-b1e-5; keys Enter
wait_for '▸ chain-sonic-b1e-5'
keys e; wait_for 'parameters · chain-sonic-b1e-5'
keys :; typed chain.grains=1; keys Enter
wait_for 'expected a whole number ≥ 2'
ok "the form rejects chain.grains=1 with the CLI's message"
keys :; typed chain.grains=1000; keys Enter
keys :; typed run.t_end=2000; keys Enter
keys :; typed integrator.active_region=false; keys Enter
wait_for 'scene is valid'
keys r
wait_for 'chain-sonic-b1e-5 ▶ running' 20
ok "chain run started"

# The first status can take a moment (the engine's first BCA evaluation).
wait_for 'pulse grain +[0-9]' 30
g1=$(field 'pulse grain'); sleep 2; g2=$(field 'pulse grain')
[ -n "$g1" ] && [ -n "$g2" ] && awk "BEGIN{exit !($g2 > $g1)}" || fail "pulse did not advance ($g1 -> $g2)"
ok "pulse position advances ($g1 -> $g2)"

keys Space; wait_for '⏸ paused'
sleep 0.5; s1=$(step_no); sleep 0.5; s2=$(step_no)
[ "$s1" = "$s2" ] || fail "paused run moved ($s1 -> $s2)"
keys s; sleep 0.5; s3=$(step_no)
[ "$s3" = $((s2 + 1)) ] || fail "single step went $s2 -> $s3"
ok "paused, then one step ($s2 -> $s3)"

keys -; wait_for 'speed cap +1e6/s'
keys Space; wait_for '▶ running'
ok "speed cap changed while running"

# Change B̃ in the form and restart: a new run (the step count starts again).
keys e; wait_for 'parameters ·'
keys :; typed chain.b=4; keys Enter; wait_for 'scene is valid'
keys r; sleep 0.5
wait_for '▶ running'
s4=$(step_no)
screen | grep -q 'BCA speed' || fail "no BCA readout after restart"
ok "restarted with B̃ = 4 (step $s4)"

keys '?'; wait_for 'one step / 100 steps'; keys Escape
ok "help overlay"

keys q
wait_for '^EXIT=0' 20
sleep 0.3
[ "$(tmux display -p -t "$S" '#{alternate_on}')" = 0 ] || fail "still on the alternate screen after quit"
cmp -s "$TMP/stty.before" "$TMP/stty.after" || { diff "$TMP/stty.before" "$TMP/stty.after"; fail "stty settings changed"; }
ok "quit: exit 0, alternate screen left, tty modes restored"

# SIGTERM while running: terminal restored, recording finished.
tmux respawn-pane -k -t "$S" \
  "cd '$PWD'; '$BIN'; echo \"EXIT=\$?\"; stty -a > '$TMP/stty.after2'; sleep 600"
wait_for 'choose a scene'; keys Enter; wait_for '▶ running|■ finished' 20
pid=$(pgrep -P "$(tmux display -p -t "$S" '#{pane_pid}')" -x grainline) || fail "no grainline process"
kill -TERM "$pid"
wait_for '^EXIT=' 20
[ "$(tmux display -p -t "$S" '#{alternate_on}')" = 0 ] || fail "SIGTERM left the alternate screen on"
grep -q ' icanon' "$TMP/stty.after2" && grep -q ' echo ' "$TMP/stty.after2" || fail "SIGTERM left the tty raw"
ok "SIGTERM: terminal restored"

mapfile -t recs < <(find sessions/runs -name '*.mcap' -newer "$TMP/start" 2>/dev/null)
if [ ${#recs[@]} -eq 0 ]; then
  echo "skip: this build wrote no recording under sessions/runs (no MCAP sink yet)"
elif "$BIN" verify --help >/dev/null 2>&1; then
  for r in "${recs[@]}"; do "$BIN" verify "$r" >/dev/null || fail "recording $r does not verify"; done
  ok "${#recs[@]} recording(s) verify"
fi
echo "$passed passed, 0 failed"
