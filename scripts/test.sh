#!/usr/bin/env bash
# Every test of the repository: the Rust workspace (`cargo test --workspace`), then the Python
# package built from this checkout into a fresh virtual environment and its pytest suite
# (python/ci.sh), with the CLI's messages compared against the binary just built.
#
# Needs the Rust toolchain and Python 3 (with venv and pip; the Python half fetches maturin, numpy
# and pytest from PyPI). Extra arguments go to `cargo test`. Skip the Python half with
# TOFU_SKIP_PYTHON=1; TOFU_TEST_TIMEOUT (seconds, default 2400) bounds the Rust tests.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo test --workspace"
# A hung test fails the run here, with its name in the log, instead of eating CI's budget.
timeout "${TOFU_TEST_TIMEOUT:-2400}" cargo test --workspace "$@"

if [ "${TOFU_SKIP_PYTHON:-0}" = 1 ]; then
  echo "== Python tests skipped (TOFU_SKIP_PYTHON=1)"
  exit 0
fi
echo "== the Python package (python/ci.sh)"
cargo build -q --bin tofu
TOFU_BIN="$PWD/target/debug/tofu" bash python/ci.sh
