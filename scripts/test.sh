#!/usr/bin/env bash
# The project's test command (README, CI): builds and installs the Python package with its test
# extras into the current Python, then runs the Rust tests, the Python tests and the stub check.
set -euo pipefail

cd "$(dirname "$0")/.."

python3 -m pip install ".[test]"
cargo test --release
python3 -m pytest -q python/tests
# The hand-written stubs (python/rotcal/*.pyi) against the installed package.
python3 -m mypy.stubtest rotcal
