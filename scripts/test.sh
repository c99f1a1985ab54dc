#!/usr/bin/env bash
# The project's test command: a new virtual environment, the project installed from its
# own files with the dev, plot and sumo extras (matplotlib for the demo's figures, Eclipse
# SUMO for the software-in-the-loop tests), then lint, format check, strict typing and the
# tests (with doctests). CI runs exactly this (see .ci/run).
#
# Then the compiled build (docs/performance.md, "The compiled build"): the wheel built with
# GLOSA_CORE_COMPILE=1 (mypyc, needs a C compiler) installed into a second environment, the
# whole test suite run against it, and the demo's JSON compared byte for byte with the pure
# build's. GLOSA_SKIP_COMPILED=1 skips this stage (a machine without a C compiler).
set -euo pipefail
cd "$(dirname "$0")/.."
VENV="${GLOSA_VENV:-.venv}"
# The checking tools at the versions this tree was checked with (see the file).
export PIP_CONSTRAINT="$PWD/scripts/ci-constraints.txt"
# Property tests with fixed examples (tests/conftest.py): a reproducible verdict.
export HYPOTHESIS_PROFILE="${HYPOTHESIS_PROFILE:-ci}"
python3 -m venv "$VENV"
"$VENV/bin/python" -m pip install --quiet --upgrade pip
"$VENV/bin/python" -m pip install --quiet -e '.[dev,plot,sumo]'
"$VENV/bin/ruff" check .
"$VENV/bin/ruff" format --check .
"$VENV/bin/mypy" --strict src tests
GLOSA_EXPECT_COMPILED=0 "$VENV/bin/python" -m pytest "$@"

if [[ "${GLOSA_SKIP_COMPILED:-0}" == 1 ]]; then
    echo "compiled build: skipped (GLOSA_SKIP_COMPILED=1)"
    exit 0
fi
CVENV="${GLOSA_COMPILED_VENV:-.venv-compiled}"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
start=$SECONDS
GLOSA_CORE_COMPILE=1 "$VENV/bin/python" -m pip wheel --quiet --no-deps . -w "$WORK/wheel"
wheel=("$WORK"/wheel/glosa_core-*.whl)
echo "compiled build: $(basename "${wheel[0]}") in $((SECONDS - start)) s"
rm -rf "$CVENV"
python3 -m venv "$CVENV"
"$CVENV/bin/python" -m pip install --quiet "${wheel[0]}[dev,plot,sumo]"
# Only tests/ (the doctests run in the pure stage: mypyc keeps no docstrings), with this
# script's pytest options. pytest puts the project root on sys.path for the tests package,
# not src/, so glosa_core comes from the compiled wheel; tests/test_compiled_build.py checks
# that with GLOSA_EXPECT_COMPILED.
GLOSA_EXPECT_COMPILED=1 "$CVENV/bin/python" -m pytest -p no:cacheprovider tests "$@"
"$CVENV/bin/python" scripts/compare_builds.py "$VENV/bin/glosa-core" "$CVENV/bin/glosa-core"
echo "compiled build, tests and comparison: $((SECONDS - start)) s"
