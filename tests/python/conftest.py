"""Shared fixtures: the FMU is built once per test session from this checkout."""
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: a long run, left out of the quick tier (tests/run_all.sh --quick)")


def build_fmu() -> pathlib.Path:
    """Builds target/fmu/TetheredAerostat.fmu with the packager and returns its path."""
    out = subprocess.run(
        ["cargo", "run", "--release", "--quiet", "--bin", "build_fmu"],
        cwd=REPO, check=True, capture_output=True, text=True,
    ).stdout.strip().splitlines()
    path = pathlib.Path(out[-1])
    assert path.is_file(), f"build_fmu did not write {path}"
    return path


@pytest.fixture(scope="session")
def fmu_path() -> pathlib.Path:
    """Path of the freshly built aerostat FMU (TETHERED_AEROSTAT_FMU overrides)."""
    given = os.environ.get("TETHERED_AEROSTAT_FMU")
    return pathlib.Path(given) if given else build_fmu()
