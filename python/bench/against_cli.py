"""The package against the command line, side by side: fig 1a's sweep and fig 2b's 101 × 101
basin, each computed and written (CSV, PNG, recording) by `pitchroll` the binary and by
`import pitchroll`, alternately; and the paper's run (T = 3000, every step: 300 001 samples),
written as CSV by the binary, returned as arrays by `pitchroll.run` and also written by it; the
medians (BENCHMARKS.md, "From Python against the command line").

    python python/bench/against_cli.py [--sweeps 5] [--basins 3] [--runs 7]

The binary is $PITCHROLL, or the release build in $CARGO_TARGET_DIR (~/.cache/pitchroll-target).
"""

import argparse
import filecmp
import os
import statistics
import subprocess
import sys
import tempfile
import time

import pitchroll

EXPERIMENTS = {
    "sweep": (
        ["sweep", "--param", "omega2", "--from", "0.40", "--to", "0.60", "--points", "81"],
        lambda: pitchroll.sweep("omega2", 0.40, 0.60, 81),
    ),
    "basin": (
        ["basin", "--omega2", "0.46", "--res", "101x101"],
        lambda: pitchroll.basin(omega2=0.46, res=(101, 101)),
    ),
}


def binary():
    target = os.environ.get("CARGO_TARGET_DIR", os.path.expanduser("~/.cache/pitchroll-target"))
    return os.environ.get("PITCHROLL", os.path.join(target, "release", "pitchroll"))


def files(folder, who, kind):
    return {ext: os.path.join(folder, f"{who}-{kind}.{ext}") for ext in ["csv", "png", "rrd"]}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sweeps", type=int, default=5)
    parser.add_argument("--basins", type=int, default=3)
    parser.add_argument("--runs", type=int, default=7)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        if args.runs:
            run_against_cli(folder, args.runs)
        for kind, repeats in [("sweep", args.sweeps), ("basin", args.basins)]:
            if not repeats:
                continue
            flags, call = EXPERIMENTS[kind]
            cli, py = [], []
            for _ in range(repeats):
                out = files(folder, "cli", kind)
                started = time.perf_counter()
                subprocess.run(
                    [binary(), *flags, "--csv", out["csv"], "--png", out["png"], "--rrd", out["rrd"]],
                    check=True, capture_output=True,
                )
                cli.append(time.perf_counter() - started)
                out = files(folder, "py", kind)
                started = time.perf_counter()
                call().write(**out)
                py.append(time.perf_counter() - started)
            for ext in ["csv", "png"]:
                if not filecmp.cmp(files(folder, "cli", kind)[ext], files(folder, "py", kind)[ext],
                                   shallow=False):
                    sys.exit(f"{kind}: the {ext} files differ")
            c, p = statistics.median(cli), statistics.median(py)
            print(f"{kind}: CLI process {c:.3f} s (range {min(cli):.3f}–{max(cli):.3f}), "
                  f"Python call + write {p:.3f} s (range {min(py):.3f}–{max(py):.3f}): "
                  f"{p / c:.2f}×")


def run_against_cli(folder, repeats):
    """The paper's run: the binary writing its CSV (no recording), `pitchroll.run` returning
    its 300 001 samples, and `pitchroll.run` followed by `write(csv=)`, alternately."""
    cli, returned, written = [], [], []
    for _ in range(repeats):
        started = time.perf_counter()
        subprocess.run([binary(), "run", "--csv", os.path.join(folder, "cli-run.csv")],
                       check=True, capture_output=True)
        cli.append(time.perf_counter() - started)
        started = time.perf_counter()
        run = pitchroll.run()
        returned.append(time.perf_counter() - started)
        assert len(run) == 300_001 and run.x.base is not None
        started = time.perf_counter()
        pitchroll.run().write(csv=os.path.join(folder, "py-run.csv"))
        written.append(time.perf_counter() - started)
    for name in ["run.csv", "run.sections.csv"]:
        if not filecmp.cmp(os.path.join(folder, f"cli-{name}"), os.path.join(folder, f"py-{name}"),
                           shallow=False):
            sys.exit(f"run: the {name} files differ")
    c = statistics.median(cli)
    for what, times in [("Python call returning the arrays", returned),
                        ("Python call + write(csv=)", written)]:
        p = statistics.median(times)
        print(f"run: CLI process writing its CSV {c:.3f} s (range {min(cli):.3f}–{max(cli):.3f}), "
              f"{what} {p:.3f} s (range {min(times):.3f}–{max(times):.3f}): {p / c:.2f}×")


if __name__ == "__main__":
    main()
