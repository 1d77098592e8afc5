"""The README's Python example runs as written (from a fresh folder)."""

from __future__ import annotations

import re
from pathlib import Path

README = Path(__file__).resolve().parents[2] / "README.md"


def test_readme_python_example_runs(tmp_path, monkeypatch):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "the README has a Python example"
    monkeypatch.chdir(tmp_path)
    env: dict = {}
    exec(compile(blocks[0], str(README), "exec"), env)   # noqa: S102 - our own README
    assert env["solution"].solved and env["report"].ok
    assert env["why"] is not None and "W" in env["why"].entities
    assert (tmp_path / "out" / "stack" / "solution.json").is_file()
