"""The API reference (docs/api, Sphinx with numpydoc) builds from the docstrings with
warnings as errors, on every test run (CI runs it through the test command)."""

from __future__ import annotations

from pathlib import Path
from typing import Final

import pytest

from tests._build import COMPILED

REPO: Final = Path(__file__).resolve().parents[1]
API: Final = REPO / "docs" / "api"


@pytest.mark.skipif(
    COMPILED, reason="built from the pure source: the compiled build keeps no docstrings"
)
def test_api_reference_builds_with_warnings_as_errors(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """sphinx-build -W --keep-going over docs/api exits 0, and every public module named
    in it is rendered (a module that failed to import would leave its page empty)."""
    build = pytest.importorskip("sphinx.cmd.build", reason="sphinx is in the dev extra")
    pytest.importorskip("numpydoc", reason="numpydoc is in the dev extra")
    out = tmp_path / "html"
    args = ["-W", "--keep-going", "-q", "-b", "html", "-d", str(tmp_path / "doctrees")]
    status = build.build_main([*args, str(API), str(out)])
    assert status == 0, capsys.readouterr().err
    modules = sorted(
        line.split("::", 1)[1].strip()
        for page in API.glob("*.rst")
        for line in page.read_text(encoding="utf-8").splitlines()
        if line.startswith(".. automodule::")
    )
    assert "glosa_core.session" in modules
    html = "".join(p.read_text(encoding="utf-8") for p in out.glob("*.html"))
    for module in modules:
        assert f'id="module-{module}"' in html, module
    assert 'id="glosa_core.session.ObuSession.evaluate"' in html
    assert 'id="glosa_core.app.evaluate"' in html
