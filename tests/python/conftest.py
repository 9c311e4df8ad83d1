"""Shared fixtures of the Python tests: the module from the build tree, the CLI beside it, the
built-in scenes and a fresh random seed per run (printed, so that a failure can be replayed with
MANIPCD_TEST_SEED)."""
import os
import secrets
import subprocess

import numpy as np
import pytest

import manipcd

SCENES = ["scene1", "scene2", "scene3"]


def pytest_report_header(config):
    return f"manipcd {manipcd.__version__} from {manipcd.__file__}, seed {SEED}"


SEED = int(os.environ.get("MANIPCD_TEST_SEED", secrets.randbits(32)))


@pytest.fixture
def seed():
    return SEED


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("MANIPCD_CLI")
    if not path or not os.access(path, os.X_OK):
        pytest.fail("MANIPCD_CLI must name the built manipcd tool (ctest sets it)")
    return path


def run_cli(cli, *args, cwd=None):
    """Runs the manipcd tool; returns (exit code, stdout, stderr)."""
    p = subprocess.run([cli, *args], capture_output=True, text=True, cwd=cwd, timeout=600)
    return p.returncode, p.stdout, p.stderr


def cli_error(cli, *args, cwd=None):
    """The one-line message the CLI prints for a bad input (without 'manipcd: error: ')."""
    code, _, err = run_cli(cli, *args, cwd=cwd)
    lines = err.strip().splitlines()
    assert code == 2, f"expected exit code 2, got {code}: {err}"
    assert len(lines) == 1, f"expected one stderr line, got: {err}"
    prefix = "manipcd: error: "
    assert lines[0].startswith(prefix), lines[0]
    return lines[0][len(prefix):]


@pytest.fixture(scope="session")
def scenarios():
    """Built-in scene name -> (robot, scene, checker), loaded once per session."""
    out = {}
    for name in SCENES:
        robot, scene = manipcd.load_scenario(name)
        out[name] = (robot, scene, manipcd.Checker(robot, scene))
    return out


def random_configurations(robot, n, rng):
    """n configurations drawn uniformly within the joint limits ([-pi, pi] where unlimited)."""
    lo = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    hi = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    return lo + (hi - lo) * rng.random((n, robot.dof))


def write_configs_csv(path, robot, Q):
    """A configurations CSV the CLI reads (radians, shortest round-trip decimal text)."""
    with open(path, "w") as f:
        f.write(",".join(robot.joint_names) + "\n")
        for q in Q:
            f.write(",".join(repr(float(v)) for v in q) + "\n")
