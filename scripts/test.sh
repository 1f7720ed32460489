#!/usr/bin/env bash
# The project's test command (README, CI): builds and installs the Python package with its test
# extras into the current Python, then runs the Rust tests, the Python tests and the stub check.
set -euo pipefail

cd "$(dirname "$0")/.."

python3 -m pip install ".[test]"
cargo test --release
python3 -m pytest -q python/tests
# stubtest imports the installed package; run it outside the source tree so that python/rotcal
# (which lacks the compiled module) does not shadow it.
(cd / && python3 -m mypy.stubtest rotcal)
