#!/usr/bin/env bash
# The Python package's tests: a fresh virtual environment under target/, the
# package installed as the README says (`pip install ./python`), then pytest.
# Needs python3 (with venv) and the CLI built (`cargo build --release`), which
# the tests compare against. Part of the README's test command.
set -euo pipefail
cd "$(dirname "$0")/.."
VENV="${PBG_VENV:-target/pyenv}"
PY="${PYTHON:-python3}"
if [ ! -x "$VENV/bin/python" ]; then
    "$PY" -m venv "$VENV"
fi
"$VENV/bin/python" -m pip install -q --upgrade pip
"$VENV/bin/python" -m pip install -q numpy pytest mypy numpydoc
"$VENV/bin/python" -m pip install -q ./python
# the CLI and the evaluator the tests compare against (a no-op when they are up to date)
cargo build --release --bin partialbigrasp -p partialbigrasp --bin partialbigrasp-eval -p partialbigrasp-eval
# run from outside the source tree, so `import partialbigrasp` is the installed package
cd python/tests && "../../$VENV/bin/python" -m pytest -q "$@" .
