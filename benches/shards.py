#!/usr/bin/env python3
"""Balance and cost of a render cut into shards, as BENCHMARKS.md reports them.

For each model and each N, renders every shard in its own process on one thread
(`nlcsg render … --shard I/N --threads 1 --stats`), one after another, and the whole picture
the same way, then prints a Markdown table:

- slowest / mean: the slowest shard's render time against the mean (the render's own
  `time` line: what a cut balances);
- fixed cost: a shard's process CPU time (user + system) beyond its render (start-up, model
  build, bounds cache, file write), the mean over the shards;
- overhead: all shards' CPU against the whole picture's, less one.

Each process is run `--repeats` times (default 2) and the fastest kept: this machine's
figures drift by 10% and more from one run to the next.

    python3 benches/shards.py [--nlcsg target/release/nlcsg] [--quick]
"""

import argparse
import os
import re
import resource
import subprocess
import sys
import tempfile

MODELS = [
    ("palms", ["palms"]),
    ("fence", ["fence"]),
    ("Figure 7", ["sierpinski", "-D", "taper=0.4"]),
]
SIZE = ["--width", "1024", "--height", "768", "--spp", "4"]


def run(nlcsg, args, repeats=1):
    """The fastest of `repeats` processes: (its render time, its CPU time)."""
    return min((run_once(nlcsg, args) for _ in range(repeats)), key=lambda rc: rc[0])


def run_once(nlcsg, args):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = subprocess.run(
        [nlcsg, "render", *args, "--threads", "1", "--stats", "--no-progress"],
        capture_output=True,
        text=True,
    )
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if out.returncode != 0:
        sys.exit(f"{args}: {out.stderr}")
    render = float(re.search(r"^time\s+([0-9.]+) s", out.stderr, re.M).group(1))
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return render, cpu


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--nlcsg", default="target/release/nlcsg")
    p.add_argument("--quick", action="store_true", help="320 x 240 x 1, N = 4 only")
    p.add_argument("--counts", default="4,8,16")
    p.add_argument("--repeats", type=int, default=2, help="runs of each, the fastest kept")
    a = p.parse_args()
    size = ["--width", "320", "--height", "240", "--spp", "1"] if a.quick else SIZE
    counts = [4] if a.quick else [int(n) for n in a.counts.split(",")]
    print("| model | N | slowest / mean | fixed cost of a shard | overhead of the cut |")
    print("|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for name, model in MODELS:
            picture = os.path.join(tmp, "p.png")
            whole_render, whole_cpu = run(a.nlcsg, [*model, *size, "-o", picture], a.repeats)
            whole_fixed = whole_cpu - whole_render
            for n in counts:
                shards = [
                    run(a.nlcsg, [*model, *size, "-o", picture, "--shard", f"{i}/{n}"], a.repeats)
                    for i in range(n)
                ]
                renders = [r for r, _ in shards]
                mean = sum(renders) / n
                fixed = sum(c - r for r, c in shards) / n
                cpu = sum(c for _, c in shards)
                print(
                    f"| {name} | {n} | {max(renders) / mean:.3f} | {fixed:.3f} s "
                    f"(whole: {whole_fixed:.3f} s of {whole_cpu:.2f} s) | "
                    f"{100 * (cpu / whole_cpu - 1):+.1f}% |",
                    flush=True,
                )


if __name__ == "__main__":
    main()
