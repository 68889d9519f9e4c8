"""Shared fixtures: the CLI binary (for equality tests) and scenario files."""

import os
import pathlib
import shutil
import subprocess

import pytest

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parents[2]
OBSTACLES = HERE / "data" / "obstacles.txt"
FAMILY = HERE / "data" / "family"


def _find_cli():
    env = os.environ.get("MODLEARN_CLI")
    if env:
        return env
    for p in (REPO / "target" / "release" / "modlearn", REPO / "target" / "debug" / "modlearn"):
        if p.exists():
            return str(p)
    return shutil.which("modlearn")


@pytest.fixture(scope="session")
def cli():
    """A function running the `modlearn` binary with the given arguments."""
    path = _find_cli()
    if path is None:
        if os.environ.get("CI"):
            pytest.fail("the modlearn CLI binary is missing: build it with `cargo build --release -p modlearn-cli`")
        pytest.skip("the modlearn CLI binary is not built (cargo build --release -p modlearn-cli)")

    def run(*args):
        out = subprocess.run([path, *map(str, args)], capture_output=True, text=True, check=False)
        if out.returncode != 0:
            raise AssertionError(f"modlearn {' '.join(map(str, args))} failed:\n{out.stderr}")
        return out.stdout

    return run


@pytest.fixture(scope="session")
def obstacles_path():
    return str(OBSTACLES)
