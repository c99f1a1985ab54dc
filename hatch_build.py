"""Wheel build hook: ``GLOSA_CORE_COMPILE=1`` compiles the core modules with mypyc.

Without the variable (the default) this hook does nothing and asks for nothing: the wheel
and the editable install are pure Python and need no C compiler. With
``GLOSA_CORE_COMPILE=1`` a standard (non-editable) wheel build also asks the build
front-end for mypy (whose ``mypyc`` compiles the same, strictly typed source), setuptools
(which drives the C compiler) and the run-time dependencies (numpy and pyproj, so that mypy
sees their types), compiles ``COMPILED_MODULES`` outside the source tree, and adds the
extension modules beside the ``.py`` files in the wheel, which Python then imports first.
An editable install stays pure even with the variable set. ``docs/performance.md`` says
which modules are compiled, why the others are not, and what differs between the builds.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

from hatchling.builders.config import BuilderConfig
from hatchling.builders.hooks.plugin.interface import BuildHookInterface

COMPILE_ENV_VAR = "GLOSA_CORE_COMPILE"

# The scalar core and the evaluate hot path (docs/performance.md, "The compiled build").
COMPILED_MODULES = (
    "_app_display",
    "_app_locate",
    "_app_model",
    "_app_trust",
    "_check",
    "_glosa_model",
    "_kinematics",
    "_map_index",
    "_match",
    "app",
    "closestnode",
    "follow",
    "frame",
    "geometry",
    "glosa",
    "greens",
    "lanematch",
    "mapdata",
    "rlvw",
    "signal",
    "signalgroup",
    "spat",
    "timemark",
    "timing",
)

_PACKAGE_DIR = Path("src") / "glosa_core"


def compile_requested() -> bool:
    """Whether the environment asks for the compiled build (``GLOSA_CORE_COMPILE=1``)."""
    return os.environ.get(COMPILE_ENV_VAR, "").strip() == "1"


class MypycBuildHook(BuildHookInterface[BuilderConfig]):
    """Compile ``COMPILED_MODULES`` with mypyc into a standard wheel when asked to."""

    PLUGIN_NAME = "custom"

    def dependencies(self) -> list[str]:
        if not compile_requested():
            return []
        return ["mypy>=1.10", "setuptools>=65", *self.metadata.core.dependencies]

    def initialize(self, version: str, build_data: dict[str, Any]) -> None:
        self._work_dir: str | None = None
        if not compile_requested() or self.target_name != "wheel" or version != "standard":
            return
        # Imported here: only a compiling build has them (see dependencies()).
        from mypyc.build import mypycify
        from setuptools import Distribution  # type: ignore[import-untyped, unused-ignore]

        root = Path(self.root)
        work = Path(tempfile.mkdtemp(prefix="glosa-core-mypyc-"))
        self._work_dir = str(work)
        sources = [str(root / _PACKAGE_DIR / f"{name}.py") for name in COMPILED_MODULES]
        cwd = Path.cwd()
        os.chdir(root)  # mypy reads [tool.mypy] (strict) from pyproject.toml here
        try:
            extensions = mypycify(
                sources,
                opt_level="3",
                group_name="glosa_core",
                target_dir=str(work / "c"),
            )
            dist = Distribution({"name": "glosa-core", "ext_modules": extensions})
            build_ext = dist.get_command_obj("build_ext")
            build_ext.build_lib = str(work / "lib")
            build_ext.build_temp = str(work / "obj")
            build_ext.parallel = os.cpu_count() or 1
            dist.run_command("build_ext")
        finally:
            os.chdir(cwd)
        lib = work / "lib"
        for built in sorted(lib.rglob("*")):
            if built.is_file():
                build_data["force_include"][str(built)] = built.relative_to(lib).as_posix()
        build_data["pure_python"] = False
        build_data["infer_tag"] = True

    def finalize(self, version: str, build_data: dict[str, Any], artifact_path: str) -> None:
        if getattr(self, "_work_dir", None):
            shutil.rmtree(str(self._work_dir), ignore_errors=True)
