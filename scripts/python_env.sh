# The project's Python environment, sourced by scripts/test.sh (and by its test).
#
# rotcal_venv DIR: creates DIR as a virtual environment with `$PYTHON -m venv` (PYTHON defaults
# to python3), or reuses it when it already is a working one, and prints its interpreter. It
# never runs pip in the interpreter it starts from, so a system Python marked
# externally-managed (PEP 668: Debian 12, Ubuntu 24.04) and a user's own environment stay
# untouched.
rotcal_venv() {
    local dir="$1" base="${PYTHON:-python3}"
    if [ -x "$dir/bin/python" ] \
        && "$dir/bin/python" -c 'import sys; sys.exit(sys.prefix == sys.base_prefix)' 2>/dev/null \
        && "$dir/bin/python" -m pip --version >/dev/null 2>&1; then
        echo "$dir/bin/python"
        return 0
    fi
    if ! "$base" -m venv --clear "$dir" >&2; then
        echo "error: '$base -m venv $dir' failed; on Debian or Ubuntu install the venv module" \
            "(apt install python3-venv) or set PYTHON to another Python 3.10+" >&2
        return 1
    fi
    echo "$dir/bin/python"
}
