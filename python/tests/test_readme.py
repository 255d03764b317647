"""The Python examples of the README and of every page in docs/ run as written.

Every ```python block of README.md and docs/*.md runs in a fresh folder and must exit 0 and
print something; `<!-- readme-test: skip REASON -->` before a block exempts it.
"""
import glob
import os
import re
import subprocess
import sys

import pytest

ROOT = os.environ.get("BARESA_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))


def pages():
    return ["README.md"] + sorted(os.path.relpath(p, ROOT) for p in glob.glob(os.path.join(ROOT, "docs", "*.md")))


def python_blocks(page):
    """(line, code) of every runnable python block of a page."""
    text = open(os.path.join(ROOT, page), encoding="utf-8").read()
    blocks = []
    for m in re.finditer(r"(<!--\s*readme-test:\s*skip[^>]*-->\s*\n)?```python\n(.*?)```", text, re.S):
        if m.group(1) is None:
            blocks.append((text.count("\n", 0, m.start(2)) + 1, m.group(2)))
    return blocks


EXAMPLES = [(page, line, code) for page in pages() for line, code in python_blocks(page)]


def test_readme_and_python_page_have_examples():
    names = {page for page, _, _ in EXAMPLES}
    assert "README.md" in names, "the README has no python example"
    assert os.path.join("docs", "python.md") in names, "docs/python.md has no python example"


@pytest.mark.parametrize("page,line,code", EXAMPLES, ids=[f"{p}:{l}" for p, l, _ in EXAMPLES])
def test_python_example_runs(tmp_path, page, line, code):
    script = tmp_path / "example.py"
    script.write_text(code)
    r = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, f"{page}:{line}: " + r.stdout + r.stderr
    assert r.stdout.strip(), f"{page}:{line}: the example prints its results"
