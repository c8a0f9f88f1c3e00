#!/usr/bin/env bash
# Installs the Python environment of the Python package's tests (run by `make test` through
# scripts/test.sh): a virtual environment in third_party/pyenv (ignored by git) with maturin,
# numpy, dask[distributed] and pytest from PyPI. Idempotent: does nothing when the environment
# has them. Needs python3 with its venv module and pip.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
env="$root/third_party/pyenv"
packages=(maturin numpy "dask[distributed]" pytest)
if [ -x "$env/bin/python" ] && "$env/bin/python" -c "import maturin, numpy, distributed, pytest" 2>/dev/null; then
    exit 0
fi
echo "installing the Python test environment into third_party/pyenv (${packages[*]})" >&2
# Without ensurepip (Debian's python3 without python3-venv), a venv without pip, given pip by
# the system's pip (22.3 or later: `--python`).
if ! python3 -m venv "$env" 2>/dev/null; then
    rm -rf "$env"
    python3 -m venv --without-pip "$env" && python3 -m pip --python "$env/bin/python" install --quiet --disable-pip-version-check pip ||
        { echo "error: cannot make a Python virtual environment in $env (apt-get install python3-venv)" >&2; exit 1; }
fi
"$env/bin/python" -m pip install --quiet --disable-pip-version-check "${packages[@]}"
