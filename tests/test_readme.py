"""The README's Python examples run as written."""

import math
import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.DOTALL)


def test_readme_has_python_examples():
    assert BLOCKS


@pytest.mark.parametrize("code", BLOCKS, ids=[f"block{i}" for i in range(len(BLOCKS))])
def test_readme_example_runs(code, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the tour writes its figure
    namespace: dict = {}
    exec(compile(code, str(README), "exec"), namespace)
    if "prediction" in namespace:
        assert math.isfinite(namespace["prediction"])
    if "mae" in namespace:  # the tour ends with its score and its figure
        assert math.isfinite(namespace["mae"]) and (tmp_path / "tour.png").exists()
