"""The README's Python example runs as written."""
import os
import re
import subprocess
import sys

import pytest


def test_readme_python_example_runs(tmp_path):
    root = os.environ.get("BARESA_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
    text = open(os.path.join(root, "README.md"), encoding="utf-8").read()
    section = text.split("\n## Python\n", 1)
    assert len(section) == 2, "README has no '## Python' section"
    body = section[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", body, re.S)
    assert blocks, "the Python section has no python code block"
    script = tmp_path / "example.py"
    script.write_text(blocks[0])
    r = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.strip(), "the example prints its results"
