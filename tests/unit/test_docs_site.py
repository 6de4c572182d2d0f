"""The documentation site (mkdocs.yml, docs/): generated pages up to date, and
``mkdocs build --strict`` passing (no broken link or anchor) where mkdocs is installed.

The build tests are skipped without the ``docs`` extra (``pip install ".[docs]"``), so the
test suite does not need it.
"""
from __future__ import annotations

import importlib.util
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from vedapy import docs_gen
from vedapy.tools import TOOLS

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"

_MISSING = [m for m in ("mkdocs", "material", "mkdocstrings", "mkdocstrings_handlers.python")
            if importlib.util.find_spec(m.split(".")[0]) is None
            or (m == "mkdocstrings_handlers.python" and importlib.util.find_spec(m) is None)]
needs_mkdocs = pytest.mark.skipif(bool(_MISSING), reason=f"the docs extra is not installed "
                                  f"(missing: {', '.join(_MISSING)}); pip install '.[docs]'")


def test_generated_pages_are_up_to_date(tmp_path):
    """models.md, config-reference.md and tools/*.md equal what docs_gen writes now
    (they are generated, never edited by hand: rerun `python -m vedapy.docs_gen docs/`)."""
    for name in ("_reference.toml", "user-guide.md"):
        shutil.copy(DOCS / name, tmp_path / name)
    shutil.copytree(DOCS / "img", tmp_path / "img")
    assert docs_gen.main([str(tmp_path)]) == 0
    written = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*.md") if p.name != "user-guide.md")
    assert {str(p) for p in written} >= {"models.md", "config-reference.md", "tools/index.md"}
    assert sorted(p.name for p in (DOCS / "tools").glob("*.md")) == sorted(p.name for p in (tmp_path / "tools").glob("*.md")), \
        "docs/tools/ has a page of a tool that no longer exists, or lacks one: rerun python -m vedapy.docs_gen docs/"
    stale = [str(p) for p in written if (DOCS / p).read_text() != (tmp_path / p).read_text()]
    assert not stale, f"generated pages out of date: {stale}; rerun python -m vedapy.docs_gen docs/"


def test_every_tool_page_is_in_the_nav():
    nav = (ROOT / "mkdocs.yml").read_text()
    missing = [t for t in TOOLS.names() if f"tools/{t}.md" not in nav]
    assert not missing, f"mkdocs.yml's nav lacks the tool pages {missing}"


@pytest.mark.parametrize("heading, anchor", [
    # anchors written by hand in the pages (and checked by mkdocs' strict build)
    ("How vedapy's numerics differ from VEDA's", "how-vedapys-numerics-differ-from-vedas"),
    ("Images: `scan.lines`, the retrace and height maps", "images-scanlines-the-retrace-and-height-maps"),
    ("Images for Gwyddion: `vedapy export`", "images-for-gwyddion-vedapy-export"),
    ("Rerun from a result file", "rerun-from-a-result-file"),
])
def test_slugify_gives_the_anchors_of_mkdocs(heading, anchor):
    assert docs_gen.slugify(heading) == anchor
    assert heading in docs_gen.guide_headings((DOCS / "user-guide.md").read_text())


def test_tool_page_links_the_user_guide_sections_that_name_it():
    page = (DOCS / "tools" / "am-scan-basic.md").read_text()
    assert "(../user-guide.md#am-scanning-am-scan-basic)" in page
    assert "`am-scan-basic/4`" in page and "VEDA manual: section III B" in page


def test_a_missing_user_guide_heading_in_the_tool_map_is_an_error():
    with pytest.raises(ValueError, match="no heading 'Nowhere'"):
        docs_gen.tool_page("force-viewer", "# Guide\n", {}, {"force-viewer": ["Nowhere"]})


def _build(config: Path, site: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(config),
                           "-d", str(site)], capture_output=True, text=True, timeout=300,
                          env={**os.environ, "NO_MKDOCS_2_WARNING": "1"})


@needs_mkdocs
def test_mkdocs_build_strict(tmp_path):
    r = _build(ROOT / "mkdocs.yml", tmp_path / "site")
    assert r.returncode == 0, r.stdout + r.stderr
    site = tmp_path / "site"
    for page in ["getting-started", "api", "benchmarks", *(f"tools/{t}" for t in TOOLS.names())]:
        assert (site / page / "index.html").exists(), page
    api = (site / "api" / "index.html").read_text()
    assert 'id="vedapy.api.run"' in api and 'id="vedapy.sweep.sweep"' in api
    assert "ex1.nc" in (site / "getting-started" / "index.html").read_text()   # the README's commands
    assert (site / "img" / "am-approach-basic-1.png").exists()
    assert (site / "figures" / "fit-prony-polypropylene.png").exists()


@needs_mkdocs
def test_mkdocs_build_strict_fails_on_a_broken_anchor(tmp_path):
    """The strict build checks anchors: the test above can fail."""
    import yaml
    docs = tmp_path / "docs"
    shutil.copytree(DOCS, docs)
    (docs / "engine.md").write_text((docs / "engine.md").read_text()
                                    + "\n[broken](user-guide.md#no-such-heading)\n")
    cfg = yaml.safe_load((ROOT / "mkdocs.yml").read_text())
    cfg["docs_dir"] = str(docs)
    plugin = next(p for p in cfg["plugins"] if isinstance(p, dict) and "mkdocstrings" in p)
    plugin["mkdocstrings"]["handlers"]["python"]["paths"] = [str(ROOT / "src")]
    snippets = next(e for e in cfg["markdown_extensions"] if isinstance(e, dict) and "pymdownx.snippets" in e)
    snippets["pymdownx.snippets"]["base_path"] = [str(ROOT)]
    (tmp_path / "mkdocs.yml").write_text(yaml.safe_dump(cfg))
    r = _build(tmp_path / "mkdocs.yml", tmp_path / "site")
    assert r.returncode != 0
    assert re.search(r"no-such-heading", r.stdout + r.stderr)
