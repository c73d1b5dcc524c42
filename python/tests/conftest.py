"""Shared fixtures: the repository, the `spacearm` binary to compare with."""

import json
import os
import signal
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def spacearm_bin() -> Path:
    """The CLI built from this checkout ($SPACEARM_BIN, else target/release)."""
    path = Path(os.environ.get("SPACEARM_BIN", REPO / "target" / "release" / "spacearm"))
    if not path.is_file():
        pytest.fail(f"no spacearm binary at {path}: build it (cargo build --release) or set SPACEARM_BIN")
    return path


def cli(*args, check=True) -> subprocess.CompletedProcess:
    """Runs `spacearm ARGS` in the repository; `check`: it must succeed."""
    done = subprocess.run(
        [str(spacearm_bin()), *map(str, args)], cwd=REPO, capture_output=True, text=True, timeout=600
    )
    if check and done.returncode != 0:
        pytest.fail(f"spacearm {' '.join(map(str, args))} failed ({done.returncode}): {done.stderr}")
    return done


def cli_error(*args) -> str:
    """The one-line message of a CLI call that fails on bad input (exit 2)."""
    done = cli(*args, check=False)
    assert done.returncode == 2, (done.returncode, done.stderr)
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), done.stderr
    return lines[0].removeprefix("error: ")


def cli_json(*args):
    return json.loads(cli(*args).stdout)


@pytest.fixture(autouse=True)
def in_repo(monkeypatch):
    """Every test runs in the repository, like the CLI calls it compares with."""
    monkeypatch.chdir(REPO)


@pytest.fixture
def ctrl_c():
    """Python's own Ctrl-C handler for the test: a process started in the
    background by a non-interactive shell (`cmd &`, nohup) inherits SIGINT
    ignored, and then `_thread.interrupt_main` does nothing."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)
