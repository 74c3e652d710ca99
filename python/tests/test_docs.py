"""Every ```python block of the README and docs/python.md runs (in a fresh folder where assets/ is the
repository's), so what they show stays true. Blocks that import bpy run in Blender's test instead
(blender/tests/test_addon.py)."""

import os
import re

import pytest

SOURCE = os.environ.get("WRINKLES_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))


def python_blocks(name):
    with open(os.path.join(SOURCE, name), encoding="utf-8") as f:
        text = f.read()
    return [b for b in re.findall(r"^```python\n(.*?)^```", text, re.S | re.M) if not re.search(r"^import bpy", b, re.M)]


BLOCKS = [(name, i, block) for name in ("README.md", "docs/python.md") for i, block in enumerate(python_blocks(name))]


def test_the_docs_have_python_blocks():
    assert len([b for b in BLOCKS if b[0] == "README.md"]) >= 1
    assert len([b for b in BLOCKS if b[0] == "docs/python.md"]) >= 2


@pytest.mark.parametrize("name, index, block", BLOCKS, ids=[f"{n}[{i}]" for n, i, _ in BLOCKS])
def test_python_block_runs(name, index, block, tmp_path, monkeypatch):
    os.symlink(os.path.join(os.path.abspath(SOURCE), "assets"), tmp_path / "assets")
    monkeypatch.chdir(tmp_path)
    exec(compile(block, f"{name} block {index}", "exec"), {"__name__": "__docs__"})
