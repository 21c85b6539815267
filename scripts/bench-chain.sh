#!/usr/bin/env bash
# Side-by-side speed of the chain engine against the C peer (../shared/peers/chain_gear6.c):
# same N, steps, dt; REPS repeats each (default 5); medians; ratios = grainline / C speed
# (> 1: grainline faster). Wall and CPU are both affected by other load on the machine.
#   scripts/bench-chain.sh            # all cases
#   REPS=3 QUICK=1 scripts/bench-chain.sh   # fewer/shorter runs
set -euo pipefail
cd "$(dirname "$0")/.."
PEERS=${PEERS:-../shared/peers}
REPS=${REPS:-5}
OUT=${OUT:-target/bench-chain}
mkdir -p "$OUT"
gcc -O3 -march=native -mprefer-vector-width=512 -fno-math-errno -o "$OUT/chain_gear6" "$PEERS/chain_gear6.c" -lm
BIN=$(cargo bench --bench chain --no-run --message-format=json 2>/dev/null |
  python3 -c 'import sys,json
for l in sys.stdin:
    m=json.loads(l)
    if m.get("reason")=="compiler-artifact" and m.get("executable") and m["target"]["name"]=="chain": print(m["executable"])' | tail -1)
C="$OUT/chain_gear6"
S=${QUICK:+1}
steps() { if [ -n "$S" ]; then echo $(( $1 / 5 )); else echo "$1"; fi; }

# case name | C args | grainline args
CASES=(
  "gear6 N=1000 dt=1e-3 (active off)|1000 $(steps 500000) --dt 1e-3 --c0 20|gear6 1000 --steps $(steps 500000) --dt 1e-3 --active 0"
  "gear6 N=1e5 dt=1e-3 (active off)|100000 $(steps 5000) --dt 1e-3 --c0 20|gear6 100000 --steps $(steps 5000) --dt 1e-3 --active 0"
  "verlet N=1000 dt=2e-4 (active off)|1000 $(steps 500000) --dt 2e-4 --verlet|verlet 1000 --steps $(steps 500000) --dt 2e-4 --active 0"
  "verlet N=1e5 dt=2e-4 (active off)|100000 $(steps 5000) --dt 2e-4 --verlet|verlet 100000 --steps $(steps 5000) --dt 2e-4 --active 0"
  "problem N=1000 B=1e-5 dt=1e-3 t_end=1000: C full vs grainline active|1000 0 --tend 1000 --dt 1e-3 --c0 20|gear6 1000 --tend 1000 --dt 1e-3 --active 1"
)

median() { python3 -c 'import sys,statistics; print(statistics.median(float(x) for x in sys.argv[1:]))' "$@"; }
field() { python3 -c 'import sys,json; print(json.loads(sys.argv[1])[sys.argv[2]])' "$1" "$2"; }

printf '%-72s %9s %9s %7s %9s %9s %7s\n' case "C wall" "rs wall" ratio "C cpu" "rs cpu" ratio
for c in "${CASES[@]}"; do
  IFS='|' read -r name cargs rargs <<<"$c"
  cw=(); rw=(); cc=(); rc=()
  for _ in $(seq "$REPS"); do
    # shellcheck disable=SC2086
    cj=$("$C" $cargs); echo "$cj" >>"$OUT/c.jsonl"; cw+=("$(field "$cj" wall_s)"); cc+=("$(field "$cj" cpu_s)")
    # shellcheck disable=SC2086
    rj=$("$BIN" $rargs); echo "$rj" >>"$OUT/rust.jsonl"; rw+=("$(field "$rj" wall_s)"); rc+=("$(field "$rj" cpu_s)")
  done
  cm=$(median "${cw[@]}"); rm_=$(median "${rw[@]}"); ccm=$(median "${cc[@]}"); rcm=$(median "${rc[@]}")
  printf '%-72s %9.4f %9.4f %7.3f %9.4f %9.4f %7.3f\n' "$name" "$cm" "$rm_" \
    "$(python3 -c "print($cm/$rm_)")" "$ccm" "$rcm" "$(python3 -c "print($ccm/$rcm)")"
done
echo "(ratio = C time / grainline time: > 1 means grainline is faster; cpu = process CPU time,"
echo " which a loaded machine inflates less than wall time; load: $(cut -d' ' -f1-3 /proc/loadavg))"

# What users run: `grainline run` (headless, progress lines on, recording off and every step
# recorded) next to the harness and the C peer, same problem, timed from outside, interleaved.
GL=${CARGO_TARGET_DIR:-target}/release/grainline
cargo build --release --quiet
if [ -z "${SKIP_COMMANDS:-}" ]; then
  if [ -n "${QUICK:-}" ]; then T=200; else T=1000; fi
  REC="$OUT/cmd.mcap"
  RUN="run chain --headless --json --set chain.grains=1000 --set integrator.dt=0.001 --set run.t_end=$T"
  echo "command path: N=1000 B=1e-5 dt=1e-3 t_end=$T ($(( T * 1000 )) steps)"
  python3 scripts/bench_commands.py "$REPS" "C peer" "$(( T * 1000 ))" \
    "C peer|||$C 1000 0 --tend $T --dt 1e-3 --c0 20" \
    "harness (active region)|||$BIN gear6 1000 --tend $T --dt 1e-3 --active 1" \
    "grainline run --no-record|||$GL $RUN --no-record" \
    "grainline run, every step recorded|||sh -c 'rm -f $REC; exec $GL $RUN --record $REC'"
fi

# Cost of the energy/finiteness guard at its default cadence (every 1000 steps) against no
# guard until the end: Gear6, N=1000, active region off.
if [ -z "${SKIP_GUARD:-}" ]; then
  g0=(); g1=()
  for _ in $(seq "$REPS"); do
    g0+=("$(field "$("$BIN" gear6 1000 --steps "$(steps 200000)" --dt 1e-3 --active 0 --guard 0)" cpu_s)")
    g1+=("$(field "$("$BIN" gear6 1000 --steps "$(steps 200000)" --dt 1e-3 --active 0 --guard 1000)" cpu_s)")
  done
  m0=$(median "${g0[@]}"); m1=$(median "${g1[@]}")
  echo "guard every 1000 steps: cpu $m1 s vs $m0 s without: cost $(python3 -c "print('%+.2f%%' % (100*($m1/$m0-1)))")"
fi

# A sonic-vacuum pulse across N = 1e6 grains, end to end (Gear6, active region on, small
# steps through the impact, then dt = 1e-2): wall time, steps, pulse speed.
if [ -z "${SKIP_CROSS:-}" ]; then
  echo "N=${CROSS_N:-1000000} crossing (grainline gear6, active region on, dt 1e-2 after 2 time units at 1e-3):"
  "$BIN" gear6 "${CROSS_N:-1000000}" --cross --dt 1e-2 --active 1 --impact-until 2 --impact-dt 1e-3
  # The same crossing as a user runs it (the README's numbers quote these two).
  N=${CROSS_N:-1000000}
  CRUN="run chain --headless --json --set chain.grains=$N --set integrator.dt=0.01 --set run.t_end=$(( N * 5 / 4 ))"
  echo "the crossing through grainline run (N=$N, dt 1e-2, t_end 1.25 N): recording off, then --log-every 100"
  python3 scripts/bench_commands.py 1 "no record" "$(( N * 125 ))" \
    "no record|||$GL $CRUN --no-record" \
    "--log-every 100|||sh -c 'rm -f $OUT/cross.mcap; exec $GL $CRUN --log-every 100 --record $OUT/cross.mcap'"
fi

# Time to a pulse speed accurate to 1e-6 relative (sonic vacuum B=1e-5, N=200 by default):
# cheapest grainline setting vs the cheapest scipy DOP853 rtol of ../shared/peers/chain_scipy.py.
if [ -z "${SKIP_ACCURACY:-}" ]; then
  python3 scripts/chain_time_to_accuracy.py "$BIN" --grains "${ACC_GRAINS:-200}" \
    --reps "${ACC_REPS:-3}" --peers "$PEERS"
fi
