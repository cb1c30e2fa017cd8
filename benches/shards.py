#!/usr/bin/env python3
"""Balance and cost of a render cut into shards, as BENCHMARKS.md reports them.

    python3 benches/shards.py balance  [--nlcsg target/release/nlcsg]
    python3 benches/shards.py overhead [--nlcsg target/release/nlcsg] [--pairs 3]
    python3 benches/shards.py fixed    [--nlcsg target/release/nlcsg]

balance: for palms, fence and Figure 7 at 512 x 384 x 1, each shard of N = 4, 8, 16 is run
under callgrind (`valgrind --tool=callgrind`), which counts instructions: the same count for
the same work whatever else the machine does (its times drift by 20% here, more than the
imbalance being measured). A shard's work is its count less the count of a render of 16 x 16
pixels (start-up, model build, file write: the same for every shard). Printed: the slowest
shard's work against the mean.

overhead: the whole picture against all 16 shards of it, at 1024 x 768 x 4 on one thread,
timed in turn (whole, shards, whole, shards, ...: pairing keeps the ratio meaningful while the
machine's speed drifts), CPU time (user + system) of the processes; printed per model: the
median ratio less one, the pairs' spread, and the fixed cost of one shard (a 16 x 16 render).

fixed: for every built-in, the fixed cost of a shard (the CPU of a 16 x 16 render, the fastest
of 3) against its render at 1024 x 768 x 4 (its CPU, one run): what 16 shards add.
"""

import argparse
import concurrent.futures
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile

MODELS = [
    ("palms", ["palms"]),
    ("fence", ["fence"]),
    ("Figure 7", ["sierpinski", "-D", "taper=0.4"]),
]


def render(nlcsg, args, out):
    return [nlcsg, "render", *args, "--threads", "1", "--no-progress", "-o", out]


def instructions(nlcsg, args, out):
    cmd = ["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null"]
    p = subprocess.run(cmd + render(nlcsg, args, out), capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"{args}: {p.stderr[-2000:]}")
    return int(re.search(r"Collected : (\d+)", p.stderr).group(1))


def cpu(cmds):
    """CPU seconds (user + system) of running `cmds` one after another."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    for c in cmds:
        p = subprocess.run(c, capture_output=True, text=True)
        if p.returncode != 0:
            sys.exit(f"{c}: {p.stderr}")
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def balance(a, tmp):
    size = ["--width", "512", "--height", "384", "--spp", "1"]
    print("| model | N | slowest / mean | work of the slowest / fastest shard |")
    print("|---|---|---|---|")
    with concurrent.futures.ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
        for name, model in MODELS:
            fixed = instructions(
                a.nlcsg, [*model, "--width", "16", "--height", "16", "--spp", "1"],
                os.path.join(tmp, "fixed.png"),
            )
            for n in [4, 8, 16]:
                jobs = [
                    pool.submit(
                        instructions, a.nlcsg,
                        [*model, *size, "--shard", f"{i}/{n}"],
                        os.path.join(tmp, f"b{i}.png"),
                    )
                    for i in range(n)
                ]
                work = [j.result() - fixed for j in jobs]
                mean = sum(work) / n
                print(
                    f"| {name} | {n} | {max(work) / mean:.3f} | "
                    f"{max(work) / 1e6:.0f} M / {min(work) / 1e6:.0f} M instructions |",
                    flush=True,
                )


def overhead(a, tmp):
    size = ["--width", "1024", "--height", "768", "--spp", "4"]
    n = 16
    print(f"| model | {n} shards / whole, CPU, median of {a.pairs} pairs (spread) | "
          "fixed cost of a shard | whole render |")
    print("|---|---|---|---|")
    for name, model in MODELS:
        picture = os.path.join(tmp, "o.png")
        whole = [render(a.nlcsg, [*model, *size], picture)]
        shards = [render(a.nlcsg, [*model, *size, "--shard", f"{i}/{n}"], picture)
                  for i in range(n)]
        tiny = [render(a.nlcsg, [*model, "--width", "16", "--height", "16", "--spp", "1"],
                       picture)]
        ratios, wholes = [], []
        for _ in range(a.pairs):
            w = cpu(whole)
            s = cpu(shards)
            ratios.append(s / w)
            wholes.append(w)
        fixed = min(cpu(tiny) for _ in range(3))
        print(
            f"| {name} | {100 * (statistics.median(ratios) - 1):+.1f}% "
            f"({100 * (min(ratios) - 1):+.1f}% to {100 * (max(ratios) - 1):+.1f}%) | "
            f"{fixed:.3f} s | {statistics.median(wholes):.2f} s |",
            flush=True,
        )


BUILT_INS = ["sierpinski", "menger", "twig", "twisted_column", "bent_column", "palm",
             "palms", "fence", "conifer"]


def fixed(a, tmp):
    print("| model | fixed cost of a shard | render, 1024 x 768 x 4 (CPU) | 16 shards add |")
    print("|---|---|---|---|")
    picture = os.path.join(tmp, "f.png")
    for m in BUILT_INS:
        tiny = render(a.nlcsg, [m, "--width", "16", "--height", "16", "--spp", "1"], picture)
        whole = render(a.nlcsg, [m, "--width", "1024", "--height", "768", "--spp", "4"], picture)
        f = min(cpu([tiny]) for _ in range(3))
        w = cpu([whole])
        print(f"| {m} | {f * 1000:.0f} ms | {w:.2f} s | {100 * 15 * f / w:.1f}% |", flush=True)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("what", choices=["balance", "overhead", "fixed"])
    p.add_argument("--nlcsg", default="target/release/nlcsg")
    p.add_argument("--pairs", type=int, default=3)
    a = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        {"balance": balance, "overhead": overhead, "fixed": fixed}[a.what](a, tmp)


if __name__ == "__main__":
    main()
