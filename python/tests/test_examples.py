"""The examples run and write their PNG."""

import os
import subprocess
import sys

import pytest


@pytest.mark.parametrize("script", ["quickstart.py", "friction_sweep.py"])
def test_example_writes_its_png(source_dir, tmp_path, script):
    png = tmp_path / (script + ".png")
    done = subprocess.run([sys.executable, source_dir / "examples" / "python" / script, png],
                          capture_output=True, text=True, timeout=300, env=os.environ)
    assert done.returncode == 0, done.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert png.stat().st_size > 10000
