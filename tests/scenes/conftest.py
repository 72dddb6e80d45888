"""Shared fixtures for the scene-level tests: they drive the built wetcd executable.

The executable is taken from the environment variable WETCD_EXE (CTest sets it to the target's
file), else build/wetcd below the repository root, which is found from this file's location.
"""
import os
import subprocess
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]
RUN_TIMEOUT_S = 120


def find_wetcd() -> Path:
    env = os.environ.get("WETCD_EXE")
    return Path(env) if env else REPO_ROOT / "build" / "wetcd"


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return REPO_ROOT


@pytest.fixture(scope="session")
def wetcd_exe() -> Path:
    exe = find_wetcd()
    if not (exe.is_file() and os.access(exe, os.X_OK)):
        pytest.fail(f"wetcd executable not found at {exe} (build it, or set WETCD_EXE)")
    return exe


@pytest.fixture(scope="session")
def run_wetcd(wetcd_exe):
    """run_wetcd(args, cwd) -> (returncode, stdout, stderr); args excludes the executable."""

    def run(args, cwd=None, timeout=RUN_TIMEOUT_S):
        try:
            proc = subprocess.run(
                [str(wetcd_exe), *[str(a) for a in args]],
                cwd=str(cwd) if cwd is not None else None,
                capture_output=True,
                text=True,
                timeout=timeout,
                stdin=subprocess.DEVNULL,
            )
        except subprocess.TimeoutExpired as e:
            pytest.fail(f"wetcd {' '.join(map(str, args))} did not finish within {timeout} s "
                        f"(stdout: {e.stdout!r}, stderr: {e.stderr!r})")
        return proc.returncode, proc.stdout, proc.stderr

    return run
