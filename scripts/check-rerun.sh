#!/usr/bin/env bash
# An independent read of grainline's Rerun output with the Python rerun-sdk's own `rerun` CLI
# (same version as the SDK built in): a saved .rrd (verify, print: entities and row counts
# against the run), a grainline MCAP recording (mcap check, mcap convert → decoded fields, not
# raw bytes), and `grainline export`'s .rrd, whose values must equal Rerun's own decoding
# of the MCAP (read with the Python SDK's RrdReader: scripts/rrd_values.py). Runs on a fresh checkout; needs python3 and network
# access to PyPI once (the virtualenv is cached under target/).
#   usage: scripts/check-rerun.sh            (GRAINLINE_BIN=path: use that binary, no build)
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=${RERUN_VENV:-target/rerun-venv}
RATE=${RATE:-30}
fail() { echo "check-rerun: FAIL: $*" >&2; exit 1; }
step() { echo "== $*" >&2; }

# The version of the Rust `rerun` crate this build links (Cargo.lock), for the Python tool.
VERSION=$(awk '/^name = "rerun"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)
[[ -n $VERSION ]] || fail "no rerun crate in Cargo.lock"
have() { [[ -x "$VENV/bin/rerun" ]] && [[ $("$VENV/bin/rerun" --version 2>/dev/null) == "rerun-cli $VERSION "* ]]; }
if ! have; then
    step "installing rerun-sdk==$VERSION into $VENV"
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install -q "rerun-sdk==$VERSION"
fi
RERUN="$VENV/bin/rerun"
"$RERUN" analytics disable >/dev/null
have || fail "expected rerun-cli $VERSION in $VENV"
step "rerun-cli $VERSION (the Rust crate's version)"

BIN=${GRAINLINE_BIN:-target/release/grainline}
if [[ -z ${GRAINLINE_BIN:-} ]]; then
    step "building grainline --features rerun"
    nice -n 15 cargo build --release --features rerun
fi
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
    # Runs of a few seconds, so the stream is decimated (~RATE samples a second).
    if [[ $KIND == chain ]]; then SETS=(--set chain.grains=2000 --set run.t_end=100); else
        SETS=(--set gas.grains=200 --set run.t_end=1e9 --set run.collisions=2000000 \
            --set record.every=20); fi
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
# At most one sample per period of wall time plus the first and last frame; at least half
# the rate (the decimator runs on the simulation's clock, whatever the load).
hi = min(int(wall * rate) + 3, steps)
lo = max(2, int(0.5 * wall * rate) - 2)
for e, n in counts.items():
    assert lo <= n <= hi, f"{e}: {n} rows, expected {lo}..{hi} (steps {steps}, wall {wall} s)"
assert len(set(counts.values())) == 1, f"series disagree: {counts}"
print(f"rows ok: {counts} for {steps} steps in {wall:.2f} s at {rate}/s", file=sys.stderr)
PY

    step "$KIND: rerun mcap check / convert"
    "$RERUN" mcap check "$TMP/$KIND.mcap" || fail "mcap check rejected $KIND.mcap"
    "$RERUN" mcap convert "$TMP/$KIND.mcap" -o "$TMP/$KIND-mcap.rrd" 2>/dev/null
    "$RERUN" rrd verify "$TMP/$KIND-mcap.rrd" || fail "converted $KIND-mcap.rrd does not verify"
    if [[ $KIND == chain ]]; then TOPIC=chain/step; else TOPIC=gas/event; fi
    "$VENV/bin/python" scripts/rrd_values.py struct "$TOPIC" "$TMP/$KIND-mcap.rrd" \
        >"$TMP/$KIND-mcap.json" || fail "converted MCAP: $TOPIC is not decoded into fields"

    step "$KIND: grainline export --every 10 → rrd verify / print, values against Rerun's MCAP import"
    "$BIN" export "$TMP/$KIND.mcap" --rrd "$TMP/$KIND-export.rrd" --every 10 --json \
        >"$TMP/$KIND-export.json"
    "$RERUN" rrd verify "$TMP/$KIND-export.rrd" || fail "export of $KIND does not verify"
    rows_of "$TMP/$KIND-export.rrd" >"$TMP/$KIND-export.rows"
    need_entities "$TMP/$KIND-export.rows" "${SERIES[@]}" run/scene
    SAMPLES=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["samples"])' "$TMP/$KIND-export.json")
    GOT=$(awk -v e="${SERIES[0]}" '$1 == e { print $2 }' "$TMP/$KIND-export.rows")
    [[ "$GOT" == "$SAMPLES" ]] || fail "export wrote $SAMPLES samples, rrd print counts $GOT"
    FRAMES=$("$BIN" inspect "$TMP/$KIND.mcap" --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["frames"]["count"])')
    if [[ $KIND == chain ]]; then
        PAIRS=("chain/energy 0 energy" "chain/pulse/grain 0 pulse_grain")
    else
        PAIRS=("gas/walls 0 e_inj_left" "gas/walls 3 e_abs_right" "gas/e_dis 0 e_dis")
    fi
    for pair in "${PAIRS[@]}"; do
        read -r entity col field <<<"$pair"
        "$VENV/bin/python" scripts/rrd_values.py scalars "$entity" "$TMP/$KIND-export.rrd" \
            >"$TMP/$KIND-$col-$field.json"
        python3 - "$TMP/$KIND-mcap.json" "$TMP/$KIND-$col-$field.json" "$col" "$field" "$FRAMES" <<'PY' || fail "$KIND: $field differs"
import json, sys
mcap, ours = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
col, field, frames = int(sys.argv[3]), sys.argv[4], int(sys.argv[5])
assert len(mcap) == frames, f"Rerun's MCAP import decoded {len(mcap)} of {frames} frames"
assert ours, "no exported samples"
for step, values in ours.items():
    theirs = float(mcap[step][field])
    assert values[col] == theirs, f"step {step}: {field} {values[col]} (export) vs {theirs} (MCAP import)"
step = list(ours)[len(ours) // 2]
print(f"{field}: all {len(ours)} exported samples equal Rerun's decoding of the MCAP "
      f"({len(mcap)} frames decoded; e.g. step {step}: {ours[step][col]})", file=sys.stderr)
PY
    done
done
echo "check-rerun: OK" >&2
