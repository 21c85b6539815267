#!/usr/bin/env bash
# End-to-end test of the TUI: drives the real binary inside tmux (send-keys / capture-pane).
# Opens the picker, edits and starts a chain preset, watches the pulse position advance,
# pauses, single-steps, halves the pace and switches recording off and on mid-run,
# restarts with a new B̃, runs a gas preset and changes its wall temperature and γ (an
# invalid γ is refused with the CLI's message), quits, and checks that the terminal came back
# (alternate screen off, same stty settings), that every recording verifies, that the gas
# recording holds the changes as events, and that the replay view shows the chain
# recording verified with its recording gap; a default chain preset is paced (still running
# after 10 s) and `:rate=2000` then `-` lowers the rate. Then: SIGTERM while running, and the tmux pane
# closed under a running TUI (it must exit and finish its recording, not spin).
# Runs in a scratch directory, so recordings land in its sessions/runs and are removed.
# Usage: scripts/tui-e2e.sh [path/to/grainline]   (default target/release/grainline)
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=$(realpath "${1:-target/release/grainline}")
TMP=$(mktemp -d)
S="grainline-e2e-$$"
RUNS="$TMP/work/sessions/runs"
mkdir -p "$TMP/work"

# Every exit path: stop the grainline processes of our panes (they finish their recordings),
# then the tmux session, then the scratch directory.
pane_procs() { # grainline processes running in session $1's pane
  local pane
  pane=$(tmux display -p -t "$1" '#{pane_pid}' 2>/dev/null) || return 0
  pgrep -P "$pane" -x grainline 2>/dev/null || true
}
stop_session() {
  local pids p
  pids=$(pane_procs "$1")
  for p in $pids; do kill -TERM "$p" 2>/dev/null || true; done
  for p in $pids; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null || true
  done
  tmux kill-session -t "$1" 2>/dev/null || true
}
cleanup() {
  stop_session "$S"
  stop_session "$S-hup"
  rm -rf "$TMP"
}
trap cleanup EXIT
trap 'exit 130' INT TERM HUP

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
prompt() { keys :; typed "$1"; keys Enter; }
field() { screen | sed -n "s|.*$1 *\([0-9][0-9.e+-]*\).*|\1|p" | head -1; }
step_no() { screen | sed -n 's/.* step \([0-9]*\) .*/\1/p' | head -1; }
passed=0
ok() { echo "ok: $*"; passed=$((passed + 1)); }

tmux new-session -d -s "$S" -x 80 -y 24 \
  "cd '$TMP/work'; stty -a > '$TMP/stty.before'; '$BIN'; echo \"EXIT=\$?\"; stty -a > '$TMP/stty.after'; sleep 600"

wait_for 'choose a scene'
[ "$(tmux display -p -t "$S" '#{alternate_on}')" = 1 ] || fail "the TUI is not on the alternate screen"
ok "picker opens on the alternate screen"

# Pick the chain preset by name, edit it (more grains, longer run) in the form.
keys o; typed chain-sonic-b1e-5; keys Enter
wait_for '▸ chain-sonic-b1e-5'
keys e; wait_for 'parameters · chain-sonic-b1e-5'
prompt chain.grains=1
wait_for 'expected a whole number (≥ 2|in \[2, 1e9\])'
ok "the form rejects chain.grains=1 with the CLI's message"
prompt chain.grains=1000
prompt run.t_end=2000
prompt integrator.active_region=false
wait_for 'scene is valid'
keys r
wait_for 'chain-sonic-b1e-5 ▶ running' 20
ok "chain run started"
# The footer names the recording: its file, its size and the free space of its disk.
wait_for '● rec (sessions/runs/)?chain-sonic-b1e-5-[0-9TZ]+\.mcap · [0-9.]+ [kMG]?B · [0-9.]+ [kMGT]?B free' 5
ok "the footer names the recording file, its size and the disk's free space"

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
keys Right; sleep 0.5; s4=$(step_no)
[ "$s4" = $((s3 + 1)) ] || fail "→ step went $s3 -> $s4"
ok "paused, then one step with s and one with → ($s2 -> $s3 -> $s4)"

# t_end = 2000: the default pace is 2000 / 30 t/s; - halves it.
wait_for 'pace 66.67 t/s'
keys -; wait_for 'speed cap +33.33 t/s'
keys Space; wait_for '▶ running'
ok "pace halved while paused (66.67 -> 33.33 t/s)"

keys R; wait_for '○ rec off'
sleep 1; keys R; wait_for '● rec'
ok "recording switched off and on mid-run"

# Change B̃ in the form and restart: a new run (the step count starts again).
keys e; wait_for 'parameters ·'
prompt chain.b=4; wait_for 'scene is valid'
keys r; sleep 0.5
wait_for '▶ running'
s5=$(step_no)
screen | grep -q 'BCA speed' || fail "no BCA readout after restart"
ok "restarted with B̃ = 4 (step $s5)"

keys '?'; wait_for 'one step / 100 steps'; keys Escape
# Two Esc bytes in one read are one key to the terminal parser: wait for the overlay to go.
for _ in $(seq 50); do screen | grep -q 'one step / 100 steps' || break; sleep 0.1; done
ok "help overlay"

# Back to the picker, over to the gas group, run the model-M preset for long enough.
keys Escape; wait_for 'choose a scene'
keys Tab; wait_for '▸ gas-'
keys o; typed gas-m-3-6; keys Enter; wait_for '▸ gas-m-3-6'
keys e; wait_for 'parameters · gas-m-3-6'
prompt run.t_end=1e7; wait_for 'scene is valid'
keys r; wait_for 'gas-m-3-6 ▶ running' 20
keys ']'; wait_for 'changed: walls T_left = 3.3, T_right = 6'
wait_for 'T_left\|T_right +3.3 \| 6'
prompt gamma=5; wait_for 'model M'
screen | grep -q 'γ  *1e-4' || fail "a refused γ changed the readout"
prompt gamma=2e-4; wait_for 'changed: γ = 0.0002'
ok "gas: wall temperature and γ changed mid-run; γ = 5 refused with the CLI's message"

keys q
wait_for '^EXIT=0' 20
sleep 0.3
[ "$(tmux display -p -t "$S" '#{alternate_on}')" = 0 ] || fail "still on the alternate screen after quit"
cmp -s "$TMP/stty.before" "$TMP/stty.after" || { diff "$TMP/stty.before" "$TMP/stty.after"; fail "stty settings changed"; }
ok "quit: exit 0, alternate screen left, tty modes restored"

mapfile -t recs < <(find "$RUNS" -name '*.mcap' 2>/dev/null | sort)
[ ${#recs[@]} -eq 3 ] || fail "expected 3 recordings (chain, chain restarted, gas) in $RUNS, found ${#recs[@]}"
for r in "${recs[@]}"; do "$BIN" verify "$r" >/dev/null || fail "recording $r does not verify"; done
ok "${#recs[@]} recordings verify"

gas=$(printf '%s\n' "${recs[@]}" | grep gas-m-3-6) || fail "no gas recording"
"$BIN" inspect "$gas" >"$TMP/inspect.txt"
grep -q 'steer .*walls T_left = 3.3, T_right = 6' "$TMP/inspect.txt" &&
  grep -q 'steer .*γ = 0.0002' "$TMP/inspect.txt" &&
  ! grep -q 'γ = 5' "$TMP/inspect.txt" || { cat "$TMP/inspect.txt"; fail "the gas recording lacks the changes"; }
ok "the gas recording holds both changes as steer events (and not the refused one)"

# Replay the first chain recording: verified, with the stretch where recording was off.
chain=$(printf '%s\n' "${recs[@]}" | grep chain-sonic | head -1)
tmux respawn-pane -k -t "$S" "cd '$TMP/work'; '$BIN' replay '$chain'; echo \"EXIT=\$?\"; sleep 600"
wait_for 'replay chain-sonic-b1e-5' 30
wait_for 'all [0-9]+ frames verified' 60
keys End; wait_for 'recording off \(steps'
keys Home; wait_for 'frame 1/'
prompt 100; wait_for 'step 100 '
keys l; wait_for 'step 101 '
keys h; keys h; wait_for 'step 99 '
keys q; wait_for '^EXIT=0' 10
ok "replay: verified, the recording gap shown, jump and ±1 frame work"

# A default chain preset in the TUI is paced to last ~30 s: still running after 10 s (at
# "max" it ends in under 2 s). `:rate=2000` is shown as the cap in force, and - lowers it.
tmux respawn-pane -k -t "$S" "cd '$TMP/work'; '$BIN' run chain --no-record; echo \"EXIT=\$?\"; sleep 600"
wait_for 'chain-sonic-b1e-5 ▶ running' 20
wait_for 'pace 7.333 t/s' 5
sleep 10
screen | grep -q '▶ running' || fail "the default chain run is not running any more after 10 s"
ok "default chain preset paced at 7.333 t/s: still running after 10 s"
prompt rate=2000; wait_for 'speed cap +2000/s'
wait_for '2000 steps/s'
sleep 2; r1=$(field 'steps/s')
keys -; wait_for 'speed cap +1000/s'
sleep 2; r2=$(field 'steps/s')
[ -n "$r1" ] && [ -n "$r2" ] && awk "BEGIN{exit !($r2 < $r1 && $r2 <= 1100)}" ||
  fail ":rate=2000 then - did not lower the rate ($r1 -> $r2 steps/s)"
ok ":rate=2000 then - lowers the rate ($r1 -> $r2 steps/s)"
keys q; wait_for '^EXIT=0' 10

# The default chain preset, paced: its pulse chart fills in as it goes (no flat line and a
# jump): after 10 s the chart box has ≥ 30 distinct columns.
distinct_columns() { # the pulse-position box of the screen on stdin: distinct non-empty columns
  python3 -c '
import sys
rows = sys.stdin.read().split("\n")
top = next(i for i, r in enumerate(rows) if "┌ pulse position" in r)
right = rows[top].index("┐")
box = []
for r in rows[top + 2:]:
    if r.startswith("└"):
        break
    box.append(r[1:right].ljust(right - 1))
cols = {"".join(r[x] for r in box) for x in range(right - 1)}
print(len({c for c in cols if c.strip()}))'
}
tmux respawn-pane -k -t "$S" "cd '$TMP/work'; '$BIN' run chain --no-record; echo \"EXIT=\$?\"; sleep 600"
wait_for 'chain-sonic-b1e-5 ▶ running' 20
sleep 10
screen | grep -q '▶ running' || fail "the default chain run is not running after 10 s"
cols=$(screen | distinct_columns)
[ "$cols" -ge 30 ] || fail "the pulse chart shows $cols distinct columns after 10 s (want ≥ 30)"
ok "default chain preset after 10 s: still running, pulse chart with $cols distinct columns"
# Nothing essential cut at 80x24: the chain footer keeps back, the recording line is there.
screen | grep -q 'Esc back' || fail "the chain footer lost 'Esc back' at 80x24"
screen | grep -q 'this run is not recorded' || fail "no recording line at 80x24"
keys q; wait_for '^EXIT=0' 10

# The gas view at 80x24: footer keeps e edit, r restart, Esc back; the ledger the wall
# temperatures and γ.
tmux respawn-pane -k -t "$S" "cd '$TMP/work'; '$BIN' run gas-m-3-6 --set run.t_end=1e7 --no-record; echo \"EXIT=\$?\"; sleep 600"
wait_for 'gas-m-3-6 ▶ running' 20
for want in 'e edit' 'r restart' 'Esc back' 'T_left\|T_right' 'γ ' 'events / wall s' 'coll. / sim t'; do
  screen | grep -Eq -- "$want" || fail "the gas view at 80x24 lost '$want'"
done
ok "gas view at 80x24: e edit, r restart, Esc back, wall temperatures, γ, both rates labelled"
keys q; wait_for '^EXIT=0' 10

# TUI replay and `replay --headless --at` print the same pulse speed (one estimator).
"$BIN" run chain --headless --record "$TMP/same.mcap" >/dev/null 2>&1 || fail "recording a chain run failed"
tmux respawn-pane -k -t "$S" "cd '$TMP/work'; '$BIN' replay '$TMP/same.mcap'; echo \"EXIT=\$?\"; sleep 600"
wait_for 'replay chain-sonic-b1e-5' 30
prompt 100000; wait_for 'step 100000 ' 20
sleep 1
tui_speed=$(screen | sed -n 's/.*│speed  *\([0-9][0-9.e+-]*\) .*/\1/p' | head -1)
tui_err=$(screen | sed -n 's/.*rel\. error  *\([0-9][0-9.e+-]*\) %.*/\1/p' | head -1)
tui_drift=$(screen | sed -n 's/.*│drift  *\([0-9-][0-9.e+-]*\) .*/\1/p' | head -1)
screen | grep -q 'fr/s' || fail "the replay header lost fr/s at 80x24"
keys q; wait_for '^EXIT=0' 10
"$BIN" replay "$TMP/same.mcap" --headless --at 100000 >"$TMP/at.txt" || fail "replay --headless --at failed"
head_speed=$(sed -n 's/^  pulse_speed  *\([^ ]*\).*/\1/p' "$TMP/at.txt")
head_drift=$(sed -n 's/^  energy_drift  *\([^ ]*\).*/\1/p' "$TMP/at.txt")
head_err=$(sed -n 's/^  rel_error  *\([^ ]*\).*/\1/p' "$TMP/at.txt")
head_err_pct=$(python3 -c "
import sys; sys.path.insert(0, '')
x = float('$head_err') * 100
import math
d = max(3 - math.floor(math.log10(abs(x))), 0)
s = f'{x:.{d}f}'.rstrip('0').rstrip('.') if '.' in f'{x:.{d}f}' else f'{x:.{d}f}'
print(s)")
[ -n "$tui_speed" ] && [ "$tui_speed" = "$head_speed" ] && [ "$tui_drift" = "$head_drift" ] &&
  [ "$tui_err" = "$head_err_pct" ] ||
  { cat "$TMP/at.txt"; fail "TUI replay (speed $tui_speed, error $tui_err %, drift $tui_drift) and replay --headless --at ($head_speed, $head_err_pct %, $head_drift) disagree"; }
ok "TUI replay and replay --headless --at agree at step 100000: speed $tui_speed, error $tui_err %, drift $tui_drift"

# Bytes per second to the terminal at 80x24 (script(1) logs every byte written to the pty):
# within chain 2.5 kB/s, gas 9 kB/s.
bytes_rate() { # preset sets...: bytes/s over 5 s of a paced run
  local preset=$1; shift
  local sets=() s
  for s in "$@"; do sets+=(--set "$s"); done
  rm -f "$TMP/typescript"
  tmux respawn-pane -k -t "$S" "cd '$TMP/work'; script -q -f -c \"'$BIN' run $preset ${sets[*]} --no-record\" '$TMP/typescript'; echo \"EXIT=\$?\"; sleep 600"
  wait_for "$preset ▶ running" 20
  sleep 2
  local b0 b1
  b0=$(stat -c %s "$TMP/typescript"); sleep 5; b1=$(stat -c %s "$TMP/typescript")
  screen | grep -q '▶ running' || fail "$preset ended during the byte count"
  keys q; wait_for '^EXIT=0' 10
  echo $(((b1 - b0) / 5))
}
chain_bps=$(bytes_rate chain-sonic-b1e-5)
gas_bps=$(bytes_rate gas-m-3-6 run.t_end=1e7)
[ "$chain_bps" -le 2500 ] || fail "chain view writes $chain_bps bytes/s to the terminal (want ≤ 2500)"
[ "$gas_bps" -le 9000 ] || fail "gas view writes $gas_bps bytes/s to the terminal (want ≤ 9000)"
ok "bytes to the terminal at 80x24: chain $chain_bps B/s (≤ 2500), gas $gas_bps B/s (≤ 9000)"

# SIGTERM while running: terminal restored, recording finished.
tmux respawn-pane -k -t "$S" \
  "cd '$TMP/work'; '$BIN'; echo \"EXIT=\$?\"; stty -a > '$TMP/stty.after2'; sleep 600"
wait_for 'choose a scene'; keys Enter; wait_for '▶ running|■ finished' 20
pid=$(pane_procs "$S")
[ -n "$pid" ] || fail "no grainline process"
kill -TERM "$pid"
wait_for '^EXIT=' 20
[ "$(tmux display -p -t "$S" '#{alternate_on}')" = 0 ] || fail "SIGTERM left the alternate screen on"
grep -q ' icanon' "$TMP/stty.after2" && grep -q ' echo ' "$TMP/stty.after2" || fail "SIGTERM left the tty raw"
ok "SIGTERM: terminal restored"

# The pane closes under a running TUI (an SSH link or tmux pane gone): it exits at once and
# its recording is finished (crossterm alone would spin on the dead tty forever).
H="$S-hup"
tmux new-session -d -s "$H" -x 80 -y 24 \
  "cd '$TMP/work'; '$BIN' run gas-m-3-6 --set run.t_end=1e7 --record '$TMP/hup.mcap'; sleep 600"
for _ in $(seq 100); do tmux capture-pane -p -t "$H" | grep -q '▶ running' && break; sleep 0.1; done
pid=$(pane_procs "$H")
[ -n "$pid" ] || fail "no grainline process in the second session"
tmux kill-session -t "$H"
for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
if kill -0 "$pid" 2>/dev/null; then
  kill -KILL "$pid"
  fail "grainline still running 5 s after its terminal went away"
fi
"$BIN" inspect "$TMP/hup.mcap" | grep -q 'state *finished' || fail "the recording was not finished on hangup"
"$BIN" verify "$TMP/hup.mcap" >/dev/null || fail "the recording made before the hangup does not verify"
ok "terminal gone: exits, recording finished and verified"

echo "$passed passed, 0 failed"
