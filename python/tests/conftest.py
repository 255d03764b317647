"""Shared fixtures of the baresa Python tests: the CLI, test meshes and a tiny schedule.

ctest runs these with PYTHONPATH pointing at the build tree's python/ folder and BARESA_CLI
at the command-line tool, so values can be compared with the C++ library's own output.
"""
import json
import os
import subprocess

import numpy as np
import pytest

import baresa


def sphere(n_theta=12, n_phi=24, radius=1.0, wobble=0.0):
    """A closed UV sphere (V, F), outward faces; `wobble` bumps the radius smoothly."""
    V = [[0.0, 0.0, radius], [0.0, 0.0, -radius]]
    for i in range(1, n_theta):
        t = np.pi * i / n_theta
        for j in range(n_phi):
            p = 2 * np.pi * j / n_phi
            r = radius * (1 + wobble * np.sin(3 * p) * np.sin(t))
            V.append([r * np.sin(t) * np.cos(p), r * np.sin(t) * np.sin(p), r * np.cos(t)])
    ring = lambda i, j: 2 + (i - 1) * n_phi + (j % n_phi)
    F = []
    for j in range(n_phi):
        F.append([0, ring(1, j), ring(1, j + 1)])
        F.append([1, ring(n_theta - 1, j + 1), ring(n_theta - 1, j)])
    for i in range(1, n_theta - 1):
        for j in range(n_phi):
            a, b, c, d = ring(i, j), ring(i + 1, j), ring(i + 1, j + 1), ring(i, j + 1)
            F.append([a, b, c])
            F.append([a, c, d])
    return np.array(V, dtype=np.float64), np.array(F, dtype=np.int64)


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("BARESA_CLI")
    if not path or not os.path.exists(path):
        pytest.skip("BARESA_CLI is not set (ctest sets it): the CLI comparisons are skipped")
    return path


def run_cli(cli, *args, expect=0):
    """Runs the CLI; returns (stdout, stderr) and checks the exit code."""
    r = subprocess.run([cli, *map(str, args)], capture_output=True, text=True)
    assert r.returncode == expect, r.stderr
    return r.stdout, r.stderr


def cli_error_message(stderr):
    """The message of the CLI's one-line error 'baresa CMD: [device ]error: MESSAGE'."""
    line = stderr.strip().splitlines()[-1]
    for marker in (": device error: ", ": error: "):
        if marker in line:
            return line.split(marker, 1)[1]
    raise AssertionError("not a CLI error line: " + line)


@pytest.fixture(scope="session")
def assets():
    here = os.path.dirname(os.path.abspath(__file__))
    return os.environ.get("BARESA_TEST_ASSETS", os.path.join(here, "..", "..", "tests", "assets"))


@pytest.fixture
def pair():
    """Two spheres of different connectivity, one bumped and shifted."""
    V, F = sphere(10, 20, 0.3)
    VT, FT = sphere(13, 26, 0.3, wobble=0.08)
    VT = VT + np.array([0.03, -0.02, 0.01])
    return V, F, VT, FT


TINY_SCHEDULE = {
    "name": "tiny",
    "description": "one short stage for the tests",
    "sigma_unit": "metres",
    "stages": [{"sigma": 0.15, "lambda": 1e3, "kernel": "varifold", "iterations": 8, "points": 3}],
}


@pytest.fixture
def tiny_schedule(tmp_path):
    path = tmp_path / "tiny.json"
    path.write_text(json.dumps(TINY_SCHEDULE))
    return str(path)
