#!/usr/bin/env bash
# Every way to lose a recording or crash a run, tried against the release binary (issue:
# nothing recorded is lost, no input crashes or stalls a run). Prints a table: case, tried,
# clean outcome, panics, hangs, data lost. As root it also mounts a 2 MB tmpfs for the
# disk-full case (and unmounts it); the Python packages it needs (zstandard, lz4, mcap) go
# into target/fault-matrix-venv. Usage: scripts/fault-matrix.sh [--quick] [--only=signals,cuts,...]
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
exec python3 scripts/fault_matrix.py "$@"
