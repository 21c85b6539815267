#!/usr/bin/env bash
# An independent read of grainline's Rerun output with the Python rerun-sdk's own `rerun` CLI
# (same version as the SDK built in): a saved .rrd (verify, print: entities and row counts
# against the run), a grainline MCAP recording (mcap check, mcap convert → decoded fields, not
# raw bytes), and `grainline export`'s .rrd. Runs on a fresh checkout; needs python3 and network
# access to PyPI once (the virtualenv is cached under target/).
#   usage: scripts/check-rerun.sh [--no-build]
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=${RERUN_VENV:-target/rerun-venv}
RATE=${RATE:-30}
fail() { echo "check-rerun: FAIL: $*" >&2; exit 1; }
step() { echo "== $*" >&2; }

if [[ ! -x "$VENV/bin/rerun" ]]; then
    step "installing rerun-sdk==0.36.3 into $VENV"
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install -q rerun-sdk==0.36.3
fi
RERUN="$VENV/bin/rerun"
"$RERUN" analytics disable >/dev/null
"$RERUN" --version | grep -q '^rerun-cli 0.36.3' || fail "expected rerun-cli 0.36.3"

if [[ "${1:-}" != "--no-build" ]]; then
    step "building grainline --features rerun"
    nice -n 19 cargo build --release --features rerun
fi
BIN=target/release/grainline
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

# Entities and rows of an .rrd, as "entity rows" lines, from `rerun rrd print` (one chunk a
# line: "Chunk(<id>) with <rows> rows (<n> static) - /<entity> - ..." style summaries).
rows_of() {
    "$RERUN" rrd print "$1" 2>/dev/null | python3 scripts/rrd_rows.py
}
need_entities() {
    local table=$1; shift
    for e in "$@"; do
        grep -q "^$e " "$table" || fail "entity $e missing from $(basename "$table" .rows).rrd"
    done
}

for KIND in chain gas; do
    step "$KIND: run --record + --rerun save="
    if [[ $KIND == chain ]]; then SETS=(--set chain.grains=200 --set run.t_end=40); else
        SETS=(--set gas.grains=200 --set run.collisions=2000000); fi
    "$BIN" run "$KIND" --headless --json "${SETS[@]}" --record "$TMP/$KIND.mcap" \
        --rerun "save=$TMP/$KIND.rrd" --rerun-rate "$RATE" >"$TMP/$KIND.json"
    STEPS=$(python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print(d.get("steps") or d.get("collisions"))' "$TMP/$KIND.json")
    WALL=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["wall_s"])' "$TMP/$KIND.json")

    step "$KIND: rerun rrd verify / print"
    "$RERUN" rrd verify "$TMP/$KIND.rrd" || fail "rrd verify rejected $KIND.rrd"
    rows_of "$TMP/$KIND.rrd" >"$TMP/$KIND.rows"
    cat "$TMP/$KIND.rows" >&2
    if [[ $KIND == chain ]]; then
        SERIES=(chain/energy chain/energy_drift chain/pulse/grain chain/pulse/max_velocity)
        need_entities "$TMP/$KIND.rows" "${SERIES[@]}" chain/grains/velocity \
            chain/grains/displacement chain/momentum run/scene run/events
    else
        SERIES=(gas/walls gas/e_dis)
        need_entities "$TMP/$KIND.rows" "${SERIES[@]}" gas/grains gas/phase gas/profile \
            run/scene run/events
    fi
    # Series rows: between 2 and rate × wall + 2 (decimated), never more than the steps.
    python3 - "$TMP/$KIND.rows" "$STEPS" "$WALL" "$RATE" "${SERIES[@]}" <<'PY' || fail "$KIND row counts"
import sys
rows = dict((l.split()[0], int(l.split()[1])) for l in open(sys.argv[1]))
steps, wall, rate = int(float(sys.argv[2])), float(sys.argv[3]), float(sys.argv[4])
counts = {e: rows[e] for e in sys.argv[5:]}
bound = int(wall * rate) + 3
for e, n in counts.items():
    assert 2 <= n <= min(bound, steps), f"{e}: {n} rows (steps {steps}, bound {bound})"
assert len(set(counts.values())) == 1, f"series disagree: {counts}"
print(f"rows ok: {counts} for {steps} steps in {wall:.2f} s at {rate}/s", file=sys.stderr)
PY

    step "$KIND: rerun mcap check / convert"
    "$RERUN" mcap check "$TMP/$KIND.mcap" || fail "mcap check rejected $KIND.mcap"
    "$RERUN" mcap convert "$TMP/$KIND.mcap" -o "$TMP/$KIND-mcap.rrd"
    "$RERUN" rrd verify "$TMP/$KIND-mcap.rrd" || fail "converted $KIND-mcap.rrd does not verify"
    "$RERUN" rrd print -vv "$TMP/$KIND-mcap.rrd" >"$TMP/$KIND-mcap.txt" 2>&1
    if [[ $KIND == chain ]]; then FIELDS=(pulse_grain energy); else FIELDS=(e_inj_left e_dis); fi
    for f in "${FIELDS[@]}"; do
        grep -q "$f" "$TMP/$KIND-mcap.txt" || fail "converted MCAP lacks decoded field $f (raw bytes only?)"
    done

    step "$KIND: grainline export → rrd verify / print"
    "$BIN" export "$TMP/$KIND.mcap" --rrd "$TMP/$KIND-export.rrd" --json >"$TMP/$KIND-export.json"
    "$RERUN" rrd verify "$TMP/$KIND-export.rrd" || fail "export of $KIND does not verify"
    rows_of "$TMP/$KIND-export.rrd" >"$TMP/$KIND-export.rows"
    need_entities "$TMP/$KIND-export.rows" "${SERIES[@]}" run/scene
    SAMPLES=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["samples"])' "$TMP/$KIND-export.json")
    GOT=$(awk -v e="${SERIES[0]}" '$1 == e { print $2 }' "$TMP/$KIND-export.rows")
    [[ "$GOT" == "$SAMPLES" ]] || fail "export wrote $SAMPLES samples, rrd print counts $GOT"
done
echo "check-rerun: OK" >&2
