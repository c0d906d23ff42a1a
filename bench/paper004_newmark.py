#!/usr/bin/env python3
"""Wall time of paper 004's 10 s backup-bearing cases on Newmark (issue 8's
1 s bar): examples/backup_bearing/dry_newmark.toml and greased_newmark.toml
(fixed 50 µs step), with one or more builds timed in the same session.

WHIRL_BINS is a colon-separated list of binaries (default: the release
build). Each round runs every file on every binary in turn, so a drift of
the shared machine's speed hits all of them alike; the solver's own wall
time (summary.json `wall_time_s`, one core) and the process's CPU time
(user + system, which a busy host's stolen time does not inflate) are
collected, and their medians over the rounds are printed with the ratio to
the first binary's. Run from
the repository root after `cargo build --release -p whirl-cli`:

    WHIRL_BINS=old/whirl:target/release/whirl python3 bench/paper004_newmark.py [ROUNDS]

Standard library only.
"""
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile

BINS = os.environ.get("WHIRL_BINS", "target/release/whirl").split(":")
FILES = ["dry_newmark.toml", "greased_newmark.toml"]


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    tmp = tempfile.mkdtemp()
    wall = {(f, b): [] for f in FILES for b in BINS}
    cpu = {(f, b): [] for f in FILES for b in BINS}
    info = {}
    try:
        for _ in range(rounds):
            for f in FILES:
                for b in BINS:
                    out = os.path.join(tmp, "run")
                    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
                    subprocess.run([b, "simulate", f"examples/backup_bearing/{f}", "--out", out,
                                    "--quiet"], check=True, capture_output=True, text=True)
                    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
                    cpu[(f, b)].append(r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime)
                    s = json.load(open(os.path.join(out, "summary.json")))
                    wall[(f, b)].append(s["wall_time_s"])
                    info[(f, b)] = (s["steps"], s["newton_iterations_mean"])
        for f in FILES:
            base = statistics.median(wall[(f, BINS[0])])
            base_cpu = statistics.median(cpu[(f, BINS[0])])
            for b in BINS:
                w, c = wall[(f, b)], cpu[(f, b)]
                steps, newton = info[(f, b)]
                print(f"{f:22} {b:28} solver wall median {statistics.median(w):.3f} s "
                      f"(min {min(w):.3f}, max {max(w):.3f}), ratio {statistics.median(w) / base:.2f}; "
                      f"process CPU median {statistics.median(c):.3f} s (min {min(c):.3f}, "
                      f"max {max(c):.3f}), ratio {statistics.median(c) / base_cpu:.2f}; "
                      f"{rounds} rounds, {steps} steps, {newton:.2f} Newton iterations a step")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
