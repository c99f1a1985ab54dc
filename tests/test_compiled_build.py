"""``glosa_core.COMPILED`` tells which build is in use, and CI checks it is the one it built.

The compiled build is a wheel built with ``GLOSA_CORE_COMPILE=1`` (``hatch_build.py``
compiles the modules it lists with mypyc). CI runs this suite twice: against the editable
pure install, then against the compiled wheel in a second environment with
``GLOSA_EXPECT_COMPILED=1`` (``scripts/test.sh``), so a compiled run that silently imported
the pure source from ``src/`` fails here.
"""

from __future__ import annotations

import ast
import importlib
import importlib.machinery
import os
from pathlib import Path

import pytest

import glosa_core

ROOT = Path(__file__).resolve().parent.parent
EXTENSION_SUFFIXES = tuple(importlib.machinery.EXTENSION_SUFFIXES)


def _compiled_module_names() -> tuple[str, ...]:
    """``COMPILED_MODULES`` as written in ``hatch_build.py`` (read, not imported)."""
    tree = ast.parse((ROOT / "hatch_build.py").read_text(encoding="utf-8"))
    for node in tree.body:
        if (
            isinstance(node, ast.Assign)
            and isinstance(node.targets[0], ast.Name)
            and node.targets[0].id == "COMPILED_MODULES"
        ):
            names = ast.literal_eval(node.value)
            assert isinstance(names, tuple)
            return tuple(str(name) for name in names)
    raise AssertionError("hatch_build.py defines no COMPILED_MODULES")


COMPILED_MODULE_NAMES = _compiled_module_names()


def test_the_build_hook_lists_the_core_and_hot_path_modules() -> None:
    core = {"glosa", "timemark", "rlvw", "signal", "_kinematics", "_check"}
    hot_path = {"app", "timing", "lanematch", "frame", "geometry", "mapdata", "spat"}
    assert core | hot_path <= set(COMPILED_MODULE_NAMES)
    for name in COMPILED_MODULE_NAMES:
        assert (ROOT / "src" / "glosa_core" / f"{name}.py").is_file()


@pytest.mark.parametrize("name", COMPILED_MODULE_NAMES)
def test_compiled_flag_matches_every_compiled_module(name: str) -> None:
    """Each listed module is an extension module exactly when ``COMPILED`` is true."""
    module = importlib.import_module(f"glosa_core.{name}")
    assert (module.__file__ or "").endswith(EXTENSION_SUFFIXES) is glosa_core.COMPILED


def test_modules_left_pure_stay_python_source() -> None:
    """The readers and the command line are never compiled (docs/performance.md)."""
    for name in ("cli", "demo", "errors", "edition", "batch", "readers"):
        module = importlib.import_module(f"glosa_core.{name}")
        assert (module.__file__ or "").endswith(".py")


def test_compiled_flag_is_the_build_ci_expects() -> None:
    """With ``GLOSA_EXPECT_COMPILED`` set (CI), ``COMPILED`` equals it, and a compiled run
    imports the installed package, not the source tree."""
    expected = os.environ.get("GLOSA_EXPECT_COMPILED")
    if expected is None:
        pytest.skip("GLOSA_EXPECT_COMPILED is not set: no expected build to compare with")
    assert expected in {"0", "1"}
    assert glosa_core.COMPILED is (expected == "1")
    package_dir = Path(glosa_core.__file__ or "").resolve().parent
    if glosa_core.COMPILED:
        assert package_dir != ROOT / "src" / "glosa_core"


def test_value_classes_pickle_round_trip_in_either_build() -> None:
    """Property of both builds: the model's and the application layer's frozen values
    survive pickling (Dask ships them to workers); the compiled build needs the
    constructor-based reducers of glosa_core._pickle for it."""
    import pickle

    from glosa_core.app import AppConfig, AppState, Fix
    from glosa_core.mapdata import IntersectionReferenceId

    values: list[object] = [
        IntersectionReferenceId(id=5, region=2),
        AppConfig(lane_acquire_fixes=2),
        AppState(),
        Fix(time_unix_s=1.7e9, lat_deg=39.6, lon_deg=-105.09, speed_mps=10.0),
    ]
    for value in values:
        assert pickle.loads(pickle.dumps(value)) == value
