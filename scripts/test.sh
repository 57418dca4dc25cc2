#!/usr/bin/env bash
# The whole test suite, on a fresh machine as on ours: `scripts/test.sh [cargo test args]`.
#
# The VTK tests read our files back with independent readers (Python's meshio and vtk).
# When the system's python3 has them, the tests use it. Otherwise they are installed once
# into a virtual environment under target/ (no system-wide install), and the tests find
# that interpreter through COLDSPRAY_PYTHON.
set -euo pipefail
cd "$(dirname "$0")/.."

readers_ok() { "$1" -c "import meshio, vtkmodules" >/dev/null 2>&1; }

if ! command -v python3 >/dev/null 2>&1; then
    echo "scripts/test.sh: python3 not found; the VTK tests need Python 3 (e.g. apt-get install python3 python3-venv)" >&2
    exit 1
fi

python=python3
if ! readers_ok python3; then
    venv=target/test-python
    if ! readers_ok "$venv/bin/python"; then
        echo "scripts/test.sh: installing meshio and vtk into $venv (once)" >&2
        rm -rf "$venv"
        if ! python3 -m venv "$venv"; then
            echo "scripts/test.sh: python3 cannot make a virtual environment (on Debian/Ubuntu: apt-get install python3-venv)" >&2
            exit 1
        fi
        "$venv/bin/python" -m pip install --quiet --disable-pip-version-check meshio vtk
        readers_ok "$venv/bin/python"
    fi
    python="$venv/bin/python"
fi
# An absolute path, its symbolic links kept: a virtual environment's interpreter is a link
# to the base one, and resolving it would leave the environment (and its readers) behind.
python="$(command -v "$python")"
case "$python" in
    /*) ;;
    *) python="$PWD/$python" ;;
esac
COLDSPRAY_PYTHON="$python"
export COLDSPRAY_PYTHON

exec cargo test --workspace "$@"
