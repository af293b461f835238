"""Shared fixtures: the `biped` CLI the Python results are compared with.

scripts/test-python.sh builds it and passes its path as BIPED_CLI; without that variable the
tests look for a release build in CARGO_TARGET_DIR or target/, and skip the comparisons (with
the reason shown) when there is none.
"""

import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _find_cli():
    env = os.environ.get("BIPED_CLI")
    if env:
        if not Path(env).is_file():
            raise RuntimeError(f"BIPED_CLI={env} is not a file")
        return env
    target = os.environ.get("CARGO_TARGET_DIR", str(ROOT / "target"))
    p = Path(target) / "release" / "biped"
    return str(p) if p.is_file() else None


class Cli:
    def __init__(self, path):
        self.path = path

    def run(self, *args, ok=True):
        """Runs `biped ARGS`; returns (stdout JSON or None, stderr, exit code)."""
        p = subprocess.run([self.path, *args], capture_output=True, text=True)
        if ok and p.returncode != 0:
            raise AssertionError(f"biped {' '.join(args)} failed: {p.stderr}")
        out = json.loads(p.stdout) if p.returncode == 0 and p.stdout.strip().startswith("{") else None
        return out, p.stderr, p.returncode


@pytest.fixture(scope="session")
def cli():
    path = _find_cli()
    if path is None:
        pytest.skip("no biped CLI: build it (cargo build --release --bin biped) or set BIPED_CLI")
    return Cli(path)
