"""The README's Python example runs and draws its plot."""

import os
import re
import subprocess
import sys

from conftest import REPO


def readme_example() -> str:
    text = (REPO / "README.md").read_text()
    section = text.split("\n## Python\n", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, re.S)
    assert len(blocks) == 1, "the Python section has one python block"
    return blocks[0]


def test_readme_example(tmp_path):
    for folder in ["robots", "scenarios"]:
        (tmp_path / folder).symlink_to(REPO / folder)
    env = dict(os.environ, MPLBACKEND="Agg")
    done = subprocess.run(
        [sys.executable, "-c", readme_example()], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stderr
    assert "success rate:" in done.stdout and "(18, 18)" in done.stdout
    png = (tmp_path / "study.png").read_bytes()
    assert png.startswith(b"\x89PNG") and len(png) > 5000
