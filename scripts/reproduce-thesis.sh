#!/usr/bin/env bash
# Reproduce the thesis' results chapter: every figure as SVG + CSV and REPORT.md with verdicts.
#   scripts/reproduce-thesis.sh            full mode  -> results/thesis
#   scripts/reproduce-thesis.sh --quick    quick mode -> results/thesis-quick
#   options: --out DIR, --jobs J (default: all cores)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release
exec target/release/grainline reproduce "$@"
