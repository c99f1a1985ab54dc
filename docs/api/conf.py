"""Sphinx configuration of the API reference, built from the docstrings (numpydoc).

Build: ``python -m sphinx -W --keep-going -b html docs/api OUT`` (``tests/test_docs.py``
does it on every test run, warnings as errors).
"""

from __future__ import annotations

import sys
from pathlib import Path

# The source tree this file belongs to, ahead of any installed copy.
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "src"))

project = "glosa_core"
author = "glosa_core developers"
copyright = "glosa_core developers, Apache-2.0"

extensions = ["sphinx.ext.autodoc", "numpydoc"]

autodoc_default_options = {"members": True, "member-order": "bysource"}
autodoc_typehints = "signature"
# numpydoc: members are listed by autodoc, not again as autosummary tables.
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False

html_theme = "alabaster"
exclude_patterns: list[str] = []
