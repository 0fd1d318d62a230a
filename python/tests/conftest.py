"""What the tests share: the command line they compare the package with, the official Rerun
reader, and the children a test starts, talks to and interrupts, every wait with a deadline."""

import os
import pathlib
import resource
import select
import shutil
import signal
import subprocess
import tempfile
import time

import pytest

# How long one command of the tools the tests call may take before the test fails: minutes on
# a loaded machine for what takes seconds on a quiet one.
COMMAND_DEADLINE = 600.0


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
            [str(binary), *map(str, args)], capture_output=True, text=True,
            timeout=COMMAND_DEADLINE, cwd=folder,
        )
        if check and done.returncode != 0:
            raise AssertionError(f"pitchroll {' '.join(map(str, args))} failed: {done.stderr}")
        return done

    return run


def rerun_cli() -> str:
    """The official Rerun command-line tool (``$RERUN_CLI``, or ``rerun`` on the path)."""
    rerun = os.environ.get("RERUN_CLI") or shutil.which("rerun")
    assert rerun, "the rerun CLI (rerun-sdk==0.36.3) is needed: set RERUN_CLI"
    return rerun


def rerun(*args) -> str:
    """What ``rerun args...`` prints; an error if it fails."""
    return subprocess.run(
        [rerun_cli(), *map(str, args)], check=True, capture_output=True, text=True,
        timeout=COMMAND_DEADLINE,
    ).stdout


def chunk_rows(rrd) -> dict:
    """Rows logged per entity, as the official reader prints the recording's chunks (`Chunk(…)
    with N rows (…) - /entity - …`), however they are chunked."""
    rows = {}
    for line in rerun("rrd", "print", rrd).splitlines():
        if line.startswith("Chunk("):
            count = int(line.split(" with ", 1)[1].split(" rows", 1)[0])
            entity = line.split(" - ")[1]
            rows[entity] = rows.get(entity, 0) + count
    return rows


def default_sigint():
    """Puts SIGINT back to its default action, for ``Popen(preexec_fn=default_sigint)``: a
    child that a test interrupts must not inherit an ignored SIGINT from whoever started the
    tests (a shell ignores it for a job it runs in the background, and exec keeps that; a
    Python started with SIGINT ignored never raises KeyboardInterrupt)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _children_cpu() -> float:
    used = resource.getrusage(resource.RUSAGE_CHILDREN)
    return used.ru_utime + used.ru_stime


class Child:
    """A child process a test talks to, used as ``with Child(args) as child:``. It starts with
    SIGINT at its default action; its standard output is read a line at a time, each line
    awaited with a deadline; its standard error goes to a file, to say what it was doing when
    a line does not come. Leaving the block kills it if it still runs."""

    def __init__(self, args, **popen):
        self._stderr = tempfile.TemporaryFile()
        self._cpu_before = _children_cpu()
        self.process = subprocess.Popen(
            [str(a) for a in args], stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
            stderr=self._stderr, preexec_fn=default_sigint, **popen,
        )
        self._pending = b""
        self.printed = []
        self.cpu = None

    def __enter__(self):
        return self

    def __exit__(self, *exception):
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait(timeout=COMMAND_DEADLINE)
        self.process.stdout.close()
        self._stderr.close()

    def what_it_said(self) -> str:
        """Its output so far, and its standard error."""
        self._stderr.seek(0)
        error = self._stderr.read().decode(errors="replace")
        return f"it printed {self.printed + [self._pending.decode(errors='replace')]!r}; " \
               f"its standard error: {error!r}"

    def line(self, within: float) -> str:
        """Its next line of output, without the newline, that must come within `within`
        seconds; the test fails with what it said if the line does not come."""
        deadline = time.monotonic() + within
        out = self.process.stdout.fileno()
        while b"\n" not in self._pending:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([out], [], [], left)[0]:
                pytest.fail(f"no line from {self.process.args[:2]} within {within} s: "
                            f"{self.what_it_said()}")
            chunk = os.read(out, 65536)
            if not chunk:
                try:
                    self.process.wait(timeout=within)
                except subprocess.TimeoutExpired:
                    pass  # closed its output, still running: said below
                pytest.fail(f"{self.process.args[:2]} closed its output (exit "
                            f"{self.process.returncode}) before the line: {self.what_it_said()}")
            self._pending += chunk
        line, self._pending = self._pending.split(b"\n", 1)
        self.printed.append(line.decode())
        return self.printed[-1]

    def cpu_so_far(self) -> float:
        """The CPU time (user and system, all its threads) it has used so far, in seconds, to
        the kernel's clock tick (Linux: /proc)."""
        fields = pathlib.Path(f"/proc/{self.process.pid}/stat").read_text().rsplit(")", 1)[1]
        utime, stime = fields.split()[11:13]
        return (int(utime) + int(stime)) / os.sysconf("SC_CLK_TCK")

    def wait(self, within: float) -> int:
        """Its exit code, once it ended within `within` seconds (the test fails with what it
        said otherwise); `self.cpu` is then the CPU time it used in all (its rusage: no other
        child may end meanwhile)."""
        try:
            self.process.wait(timeout=within)
        except subprocess.TimeoutExpired:
            pytest.fail(f"{self.process.args[:2]} still running after {within} s: "
                        f"{self.what_it_said()}")
        self.cpu = _children_cpu() - self._cpu_before
        return self.process.returncode
