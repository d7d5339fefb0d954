#!/usr/bin/env bash
# Every benchmark of tofu beside its peer tool, in one run. Each script builds our Rust example in
# release mode, builds the same inputs, times the peer (gudhi, scipy, potpourri3d, pyFM) and ours, checks
# that the results agree, and prints one table. Output also goes to bench/results/<name>.txt.
#
#   python3 -m venv /tmp/tofu-venv && /tmp/tofu-venv/bin/pip install numpy scipy gudhi potpourri3d pyfmaps POT
#   PYTHON=/tmp/tofu-venv/bin/python bench/run_all.sh            # all benchmarks
#   PYTHON=/tmp/tofu-venv/bin/python bench/run_all.sh eigen      # one of them
#
# Real data is read from $TOFU_DATA (default: ../shared/data beside the repository).
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3}
export TOFU_DATA=${TOFU_DATA:-$(cd .. && pwd)/shared/data}
if [ ! -d "$TOFU_DATA/faust" ]; then
  echo "FAUST not found under TOFU_DATA=$TOFU_DATA; the benchmarks need ../shared/data/faust" >&2
  exit 1
fi
cargo build --release -q --examples --workspace
mkdir -p bench/results
names=${*:-persistence distance eigen geodesic optim_lbfgs fmaps}
for name in $names; do
  echo "=== $name"
  "$PYTHON" "bench/$name.py" 2>&1 | tee "bench/results/$name.txt"
done
