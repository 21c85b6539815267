#!/usr/bin/env bash
# A recording onto a full disk: mounts a 2 MB tmpfs (needs root: `mount -t tmpfs`), records
# a gas run that wants ~100 MB onto it, and checks what the run reports and leaves: exit 1,
# a free-space warning before it starts, `"recording": {"ok": false, "error": ...}` in its
# JSON, and a file that opens and verifies with exactly the frames the JSON counts.
# Without root it says so and exits 0 (tests/record_safety.rs covers the same with a
# file-size limit, which needs no privileges).
# Usage: [GRAINLINE_BIN=PATH] scripts/record-disk-full.sh
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -n "${GRAINLINE_BIN:-}" ]; then
  BIN=$GRAINLINE_BIN
else
  nice -n 15 cargo build --release --quiet
  BIN=target/release/grainline
fi
BIN=$(realpath "$BIN")
if [ "$(id -u)" != 0 ]; then
  echo "record-disk-full: needs root to mount a tmpfs; skipped" >&2
  exit 0
fi
TMP=$(mktemp -d)
MNT=$TMP/disk
mkdir -p "$MNT"
mount -t tmpfs -o size=2m tmpfs "$MNT"
trap 'umount "$MNT" 2>/dev/null || true; rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

set +e
"$BIN" run gas --headless --json --set run.t_end=1500 --record "$MNT/g.mcap" \
  >"$TMP/out.json" 2>"$TMP/err"
code=$?
set -e
grep -v '%' "$TMP/err" | sed 's/^/  stderr: /'
[ "$code" = 1 ] || fail "exit $code, expected 1"
grep -q 'may not fit' "$TMP/err" || fail "no free-space warning before the run"
frames=$(python3 - "$TMP/out.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))["recording"]
assert r["ok"] is False, r
assert "No space left on device" in r["error"], r
print(r["frames"])
PY
) || fail "the JSON does not report the failed recording"
"$BIN" inspect --json "$MNT/g.mcap" >"$TMP/inspect.json" || fail "the file left does not open"
held=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["frames"]["count"])' "$TMP/inspect.json")
[ "$held" = "$frames" ] || fail "the file holds $held frames, the JSON says $frames"
"$BIN" verify "$MNT/g.mcap" || fail "what was written does not verify"
echo "ok: exit 1, recording.ok = false, $frames frames kept on a full 2 MB disk and they verify"
