"""Shared fixtures of the Python module's tests (docs/python.md).

ctest runs them with Debian's interpreter, PYTHONPATH=build/python and
BALANCEBOT=build/balancebot: the module's results are checked against what the
program prints or writes for the same input, and against analytic cases.
"""
import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(os.environ.get("BB_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


@pytest.fixture(scope="session")
def bb():
    import balancebot
    return balancebot


@pytest.fixture(scope="session")
def cli():
    """Runs the balancebot program: cli(args...) -> CompletedProcess (text)."""
    exe = os.environ.get("BALANCEBOT", str(ROOT / "build" / "balancebot"))
    assert os.access(exe, os.X_OK), f"the balancebot program is not built: {exe}"

    def run(*args, check=True):
        p = subprocess.run([exe, *map(str, args)], capture_output=True, text=True)
        if check:
            assert p.returncode == 0, f"balancebot {' '.join(map(str, args))} failed ({p.returncode}): {p.stderr}"
        return p

    return run


@pytest.fixture(scope="session")
def cli_json(cli):
    return lambda *args: json.loads(cli(*args, "--json").stdout)
