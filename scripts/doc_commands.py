#!/usr/bin/env python3
"""Runs, as written, every shell command that README.md and docs/guide.md show in a
```sh block, from the repository's root, and fails if one fails. A command that
needs what CI cannot give it (Slurm, an interrupted run) or that CI already runs on
its own (the test command, `runner check`), or that takes minutes, is listed in SKIP
with the reason; before a command that needs earlier output, SETUP runs it.

    python3 scripts/doc_commands.py          # list the commands and what is skipped
    python3 scripts/doc_commands.py --run    # run them (CI does)
"""
import argparse
import pathlib
import re
import shutil
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
DOCS = ["README.md", "docs/guide.md"]
RUNNER = "cargo run --release -p runner --"

# A command containing the key is not run, for the reason given.
SKIP = {
    "cargo test --workspace": "the test command: CI runs it first",
    "runner -- check": "CI runs `runner check --seeds 20` on its own (minutes)",
    "experiments/compare.toml": "11 minutes; `runner check` re-runs it",
    "experiments/forest.toml": "a minute; `runner check` re-runs it",
    "submit.sh": "needs Slurm: scripts/slurm/test-local.sh runs it on a local cluster",
    "resume.sh": "needs Slurm: scripts/slurm/test-local.sh runs it on a local cluster",
    "squeue": "needs Slurm",
    "update-results.sh": "regenerates every committed result (3 minutes); `runner check` compares them",
    "scripts/bench.sh": "the benchmarks take tens of minutes; CI runs them as smoke runs",
    "# killed part way": "needs a run killed part way: the interrupt tests kill one",
    "--resume": "needs a run killed part way: the interrupt tests resume one",
    "pip install ./crates/python": "installs into the Python that runs it: scripts/python-test.sh installs it in a venv",
    "import dubins_avoid": "needs the package installed: scripts/python-test.sh runs it in its venv",
    "scripts/python-test.sh": "CI runs it on its own, after the tests",
    "safe -- --ignored": "the 10,000-episode safety run takes 40 minutes; CI runs 150 of its episodes in the tests",
    "screenshot.sh": "needs Chromium, npm and network: taken by hand for docs/planner_arena.png",
    "plannerarena": "a web server that runs until stopped: scripts/python-test.sh loads the export with Planner Arena's loader",
}

# Run before the command containing the key (what it reads).
SETUP = {
    "merge --out /tmp/s": [
        f"{RUNNER} experiments/sweep.toml --shard 1/3 --out /tmp/s/shard-1",
        f"{RUNNER} experiments/sweep.toml --shard 3/3 --out /tmp/s/shard-3",
    ],
}

# Output folders the commands write, removed first so that each run starts clean.
SCRATCH = ["/tmp/sweep", "/tmp/s", "/tmp/swerve", "/tmp/occupancy", "/tmp/geojson"]


def commands():
    """(file, command) for every command line of every sh block, in order."""
    out = []
    for name in DOCS:
        text = (ROOT / name).read_text()
        for block in re.findall(r"```(?:sh|bash)\n(.*?)```", text, re.S):
            for line in block.replace("\\\n", " ").splitlines():
                line = line.strip()
                if line and not line.startswith("#"):
                    out.append((name, line))
    return out


def skipped(command):
    return next((why for key, why in SKIP.items() if key in command), None)


def run(command):
    start = time.monotonic()
    done = subprocess.run(["bash", "-o", "pipefail", "-c", command], cwd=ROOT, capture_output=True, text=True, timeout=600)
    seconds = time.monotonic() - start
    if done.returncode != 0:
        sys.stderr.write(done.stdout[-2000:] + done.stderr[-4000:])
    return done.returncode, seconds


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", action="store_true", help="run the commands")
    args = parser.parse_args()
    if args.run:
        for d in SCRATCH:
            shutil.rmtree(d, ignore_errors=True)
    seen, failed, ran = set(), [], 0
    for name, command in commands():
        bare = re.sub(r"\s+#\s.*$", "", command)
        if bare in seen:
            continue
        seen.add(bare)
        why = skipped(command)
        if why:
            print(f"skip  {name}: {command}\n      ({why})")
            continue
        if not args.run:
            print(f"run   {name}: {command}")
            continue
        for key, setup in SETUP.items():
            if key in command:
                for s in setup:
                    code, _ = run(s)
                    if code != 0:
                        failed.append(f"{name}: setup {s} (exit {code})")
        code, seconds = run(command)
        ran += 1
        print(f"{'ok  ' if code == 0 else 'FAIL'}  {name}: {command} ({seconds:.1f} s)", flush=True)
        if code != 0:
            failed.append(f"{name}: {command} (exit {code})")
    if args.run:
        print(f"{ran} commands run, {len(failed)} failed")
    if failed:
        sys.exit("failed:\n" + "\n".join(failed))


if __name__ == "__main__":
    main()
