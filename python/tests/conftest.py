"""Shared fixtures: the repository root and the auvtrack command-line
program built by cargo (the CLI is the reference the Python results must
equal)."""

from __future__ import annotations

import os
import pathlib
import shutil
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root() -> pathlib.Path:
    return ROOT


@pytest.fixture(scope="session")
def cli() -> str:
    """Path of the `auvtrack` binary: $AUVTRACK_CLI, else the one cargo
    built under target/ (release preferred), else built now with cargo."""
    env = os.environ.get("AUVTRACK_CLI")
    if env:
        return env
    for profile in ("release", "debug"):
        exe = ROOT / "target" / profile / "auvtrack"
        if exe.exists():
            return str(exe)
    if shutil.which("cargo") is None:
        pytest.skip("no auvtrack binary and no cargo to build it")
    subprocess.run(["cargo", "build", "-p", "auvtrack"], cwd=ROOT, check=True)
    return str(ROOT / "target" / "debug" / "auvtrack")


@pytest.fixture
def run_cli(cli, tmp_path):
    """Run the CLI in a temporary folder; returns the completed process."""

    def go(*args: str, check: bool = True) -> subprocess.CompletedProcess:
        p = subprocess.run(
            [cli, *args], cwd=tmp_path, capture_output=True, text=True
        )
        if check and p.returncode not in (0, 1):
            raise AssertionError(f"auvtrack {' '.join(args)}: {p.returncode}\n{p.stderr}")
        return p

    return go


def read_csv(path: pathlib.Path):
    """A CSV as (header, rows of str)."""
    import csv

    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]
