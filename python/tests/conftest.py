"""What the tests share: the command line they compare the package with."""

import os
import pathlib
import subprocess

import pytest


def _binary() -> pathlib.Path:
    given = os.environ.get("PITCHROLL")
    if given:
        return pathlib.Path(given).resolve()
    target = os.environ.get("CARGO_TARGET_DIR", os.path.expanduser("~/.cache/pitchroll-target"))
    return pathlib.Path(target) / "release" / "pitchroll"


@pytest.fixture(scope="session")
def cli(tmp_path_factory):
    """Runs the `pitchroll` command line (``$PITCHROLL``, or the release build in
    ``$CARGO_TARGET_DIR``): ``cli(args...)`` → the finished process. It runs in a folder of
    its own, so that the default outputs of a command (``recordings/…``) land there, not in
    the repository."""
    binary = _binary()
    if not binary.is_file():
        pytest.fail(f"no pitchroll binary at {binary}: cargo build --release, or set PITCHROLL")
    folder = tmp_path_factory.mktemp("cli")

    def run(*args, check=True):
        done = subprocess.run(
            [str(binary), *map(str, args)], capture_output=True, text=True, timeout=600,
            cwd=folder,
        )
        if check and done.returncode != 0:
            raise AssertionError(f"pitchroll {' '.join(map(str, args))} failed: {done.stderr}")
        return done

    return run
