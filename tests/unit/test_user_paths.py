"""What a pip-installed user reads (the examples `vedapy examples show` prints, the packaged
data, the docs) never points to files only a source checkout or the developers' machine
has (VEDA's reference runs, the test suite, the benchmarks)."""
from importlib import resources
from pathlib import Path

import pytest

import vedapy

DEVELOPER_PATH = r"veda-reference|\.\./shared|/work/|\btests/|\bbenchmarks/|\bsrc/vedapy|inputs\.json"
DOCS = sorted((Path(__file__).resolve().parents[2] / "docs").glob("*.md"))


def _user_texts():
    for name in vedapy.examples.names():
        yield f"example {name}", vedapy.examples.text(name)
    for f in (resources.files("vedapy.examples") / "data").iterdir():
        if f.name.endswith(".csv"):
            yield f"data {f.name}", "\n".join(line for line in f.read_text().splitlines()
                                               if line.startswith("#"))
    for doc in DOCS:
        yield f"docs/{doc.name}", doc.read_text()


@pytest.mark.parametrize("where, text", list(_user_texts()), ids=lambda v: v if len(v) < 40 else "")
def test_no_developer_paths(where, text):
    import re
    hits = [m.group(0) for m in re.finditer(DEVELOPER_PATH, text)]
    assert not hits, f"{where} points to {hits}"


def test_the_docs_were_found():
    assert len(DOCS) >= 4
