#!/usr/bin/env bash
# The project's test command: a new virtual environment, the project installed from its
# own files with the dev, plot and sumo extras (matplotlib for the demo's figures, Eclipse
# SUMO for the software-in-the-loop tests), then lint, format check, strict typing and the
# tests (with doctests). CI runs exactly this (see .ci/run).
set -euo pipefail
cd "$(dirname "$0")/.."
VENV="${GLOSA_VENV:-.venv}"
python3 -m venv "$VENV"
"$VENV/bin/python" -m pip install --quiet --upgrade pip
"$VENV/bin/python" -m pip install --quiet -e '.[dev,plot,sumo]'
"$VENV/bin/ruff" check .
"$VENV/bin/ruff" format --check .
"$VENV/bin/mypy" --strict src tests
"$VENV/bin/python" -m pytest "$@"
