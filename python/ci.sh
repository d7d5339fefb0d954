#!/usr/bin/env bash
# Build and test the Python package the way a user installs it: a fresh virtual environment in a
# temporary folder, `pip install ./python pytest` (plus gudhi and POT when their wheels install,
# for the comparisons with gudhi), then `pytest python/tests -q`; the environment is removed at
# the end. Run from anywhere: `bash python/ci.sh`.
#
# Environment: PYTHON (default python3) picks the interpreter; CARGO_TARGET_DIR (default
# python/target) where cargo builds, reused between runs; TOFU_BIN, if it names a built `tofu`,
# lets the tests compare error messages with the CLI's. Extra arguments go to pytest.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
python="${PYTHON:-python3}"
venv="$(mktemp -d "${TMPDIR:-/tmp}/tofu-shapes-ci.XXXXXX")"
trap 'rm -rf "$venv"' EXIT

echo "== python/ci.sh: fresh virtual environment ($("$python" --version))"
"$python" -m venv "$venv"
pip=("$venv/bin/python" -m pip --disable-pip-version-check -q)
"${pip[@]}" install --upgrade pip
echo "== pip install ./python pytest"
start=$(date +%s)
"${pip[@]}" install ./python pytest
echo "   built and installed in $(( $(date +%s) - start )) s"
# The comparisons with gudhi are skipped when it is not installed; install it only as a wheel.
if "${pip[@]}" install --only-binary :all: gudhi pot; then
  echo "   gudhi and POT installed: the gudhi comparisons run"
else
  echo "   gudhi or POT has no wheel here: the gudhi comparisons are skipped"
fi
echo "== pytest python/tests"
cd "$venv"  # import the installed package, not the source folder
"$venv/bin/python" -m pytest "$root/python/tests" -q -p no:cacheprovider "$@"
