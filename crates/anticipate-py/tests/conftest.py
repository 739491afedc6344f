"""Shared fixtures: the repository, its robot log, and the `anticipate` binary."""

import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[3]
ROBOT = ROOT / "examples" / "robot.csv"


@pytest.fixture(scope="session")
def robot():
    """examples/robot.csv: columns t, distance, reward (600 rows), as float64."""
    data = np.genfromtxt(ROBOT, delimiter=",", names=True)
    return {name: np.ascontiguousarray(data[name]) for name in data.dtype.names}


@pytest.fixture(scope="session")
def cli():
    """The `anticipate` binary, built by cargo in release mode (ANTICIPATE_CLI names a
    built one). Skipped where there is no cargo (an installed wheel without the sources)."""
    given = os.environ.get("ANTICIPATE_CLI")
    if given:
        return given
    if shutil.which("cargo") is None or not (ROOT / "Cargo.toml").exists():
        pytest.skip("no cargo and repository here to build the anticipate binary")
    out = subprocess.run(
        ["cargo", "build", "--release", "-p", "anticipate-cli", "--message-format=json"],
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    for line in out.splitlines():
        msg = json.loads(line)
        if msg.get("reason") == "compiler-artifact" and msg.get("executable") and msg["target"]["name"] == "anticipate":
            return msg["executable"]
    raise RuntimeError("cargo built no anticipate binary")


def run_cli(cli, *args, cwd=None):
    """Runs `anticipate ARGS`; returns its summary (the JSON on standard output)."""
    p = subprocess.run([cli, *map(str, args)], cwd=cwd, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)


def read_trace(path):
    """A trace CSV of `anticipate learn --trace` as a dict of float64 columns."""
    data = np.genfromtxt(path, delimiter=",", names=True, deletechars="")
    return {name: data[name] for name in data.dtype.names}


def bits(a):
    """The IEEE-754 bits of a float64 array, to compare to the last bit."""
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)
