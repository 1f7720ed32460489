#!/usr/bin/env bash
# The project's test command (README, CI). In the project's own virtual environment (.venv,
# created on first use; never the interpreter's own site-packages) it builds the abi3 wheel
# with maturin, installs it with its test extras, then runs the Rust tests, the Python tests
# (which also install that wheel into a clean venv, outside the source tree) and the stub check.
set -euo pipefail

cd "$(dirname "$0")/.."
source scripts/python_env.sh

py="$(rotcal_venv .venv)"
"$py" -m pip install --quiet "maturin>=1.9.4,<2"
rm -rf target/wheels
"$(dirname "$py")/maturin" build --release --out target/wheels
wheel="$(ls target/wheels/rotcal-*.whl)"
"$py" -m pip install --force-reinstall --no-deps "$wheel"
"$py" -m pip install "$wheel[test]"
cargo test --release
ROTCAL_WHEEL="$PWD/$wheel" "$py" -m pytest -q python/tests
# The hand-written stubs (python/rotcal/*.pyi) against the installed package.
"$py" -m mypy.stubtest rotcal
