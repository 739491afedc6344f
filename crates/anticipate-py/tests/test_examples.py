"""The scripts of examples/python run as the README says, and print what they claim."""

import subprocess
import sys

import pytest

from conftest import ROOT


@pytest.mark.parametrize(
    "script, expected",
    [
        ("numpy_log.py", "desired_min 74.99, desired_max 425.50"),
        ("gymnasium_env.py", "desired (cos, sin, velocity): [ 1."),
        ("fleet.py", "Dask, 2 workers: the same numbers, bit for bit"),
    ],
)
def test_example_runs(script, expected, tmp_path):
    p = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "python" / script)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 0, p.stderr
    assert expected in p.stdout, p.stdout
