#!/usr/bin/env bash
# Regenerate the golden recordings in tests/golden/ (checked by tests/record_golden.rs, which
# verifies them with the current binary: a change of file format or of the engines' bits
# makes that test fail). Regenerate only on purpose, say why in the commit, and commit the
# new files together with the change that needed them.
# Usage: scripts/make-golden.sh
set -euo pipefail
cd "$(dirname "$0")/.."
nice -n 15 cargo build --release --quiet
BIN=target/release/grainline
OUT=tests/golden
mkdir -p "$OUT"
# The exact commands (tests/record_golden.rs re-runs nothing: it verifies these files).
"$BIN" run chain-sonic-b4 --set chain.grains=50 --set run.t_end=3 \
  --set record.keyframe_every=500 --headless --json --force --record "$OUT/chain-small.mcap" > /dev/null
"$BIN" run gas-m-3-6 --set gas.grains=100 --set gas.length=100 --set run.collisions=2000 \
  --set record.keyframe_every=500 --headless --json --force --record "$OUT/gas-small.mcap" > /dev/null
for f in "$OUT"/chain-small.mcap "$OUT"/gas-small.mcap; do
  "$BIN" verify "$f"
  "$BIN" inspect --json "$f" | python3 -c 'import json,sys; v=json.load(sys.stdin); print("%s: %d steps, %d keyframes, %d bytes" % (v["path"], v["steps"], len(v["keyframes"]), v["bytes"]))'
done
