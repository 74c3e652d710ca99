"""The Python module's cost, measured as ratios in one run (absolute times drift on a shared machine):

  PYTHONPATH=build/rel/python /usr/bin/python3 bench/python_bench.py [--quads N] [--smoke]

1. overhead: one frame through Topology.weights (argument checks, the array views, the GIL released
   and taken back) against the same frame computed in a C++ loop on the same topology and scratch
   (Topology._core_seconds), on an N x N grid of quads (default 708: 1,002,528 triangles), both on
   one thread and on every core; single frames alternate and the ratio of the medians is reported.
2. overlap: two Python threads, each weighing its own topology, against one thread doing the same
   frames alone: 1.0 when they run fully in parallel (the GIL released), 2.0 when they take turns.
"""

import argparse
import os
import statistics
import threading
import time

import numpy as np

import wrinkles


def grid(n):
    xs, ys = np.meshgrid(np.arange(n + 1, dtype=np.float32), np.arange(n + 1, dtype=np.float32))
    positions = np.stack([xs.ravel(), ys.ravel(), np.zeros(xs.size, np.float32)], axis=1)
    v = np.arange((n + 1) * (n + 1), dtype=np.uint32).reshape(n + 1, n + 1)
    a, b, c, d = v[:-1, :-1].ravel(), v[:-1, 1:].ravel(), v[1:, :-1].ravel(), v[1:, 1:].ravel()
    return positions, np.concatenate([np.stack([a, b, c], 1), np.stack([b, d, c], 1)])


def python_seconds(topology, deformed, out, repeats, threads):
    start = time.perf_counter()
    for _ in range(repeats):
        topology.weights(deformed, out=out, threads=threads)
    return (time.perf_counter() - start) / repeats


def overhead(topology, deformed, threads, frames):
    """Single frames alternating between the two ways, `frames` of each; the ratio of the medians
    (the machine's noise, a few per cent from one frame to the next, mostly cancels)."""
    out = np.empty(topology.vertex_count, np.float32)
    python_seconds(topology, deformed, out, 2, threads)  # warm: scratch, pool, caches
    py, core = [], []
    for _ in range(frames):
        py.append(python_seconds(topology, deformed, out, 1, threads))
        core.append(topology._core_seconds(deformed, repeats=1, threads=threads))
    p, c = statistics.median(py), statistics.median(core)
    return p / c, p, c


def overlap(a, b, frames_a, frames_b, repeats):
    def run(topology, frames):
        for _ in range(repeats):
            for f in frames:
                topology.weights(f, threads=1)

    run(a, frames_a[:1])
    run(b, frames_b[:1])
    start = time.perf_counter()
    run(a, frames_a)
    alone = time.perf_counter() - start
    threads = [threading.Thread(target=run, args=(a, frames_a)), threading.Thread(target=run, args=(b, frames_b))]
    start = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    together = time.perf_counter() - start
    return together / alone, alone, together


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quads", type=int, default=708, help="grid size: 2 N^2 triangles (default 708, about 1M)")
    parser.add_argument("--smoke", action="store_true", help="a small grid and few repeats: that it runs (CI)")
    args = parser.parse_args()
    n, frames, repeats = (100, 5, 3) if args.smoke else (args.quads, 60, 5)
    positions, indices = grid(n)
    rng = np.random.default_rng(1)
    deformed = (positions + rng.normal(0, 0.05, positions.shape)).astype(np.float32)
    topology = wrinkles.Topology(positions, indices)
    cores = os.cpu_count() or 1
    print(f"grid {n} x {n}: {topology.face_count} triangles, {topology.vertex_count} vertices")
    for threads in sorted({1, cores}):
        ratio, py, core = overhead(topology, deformed, threads, frames)
        print(f"overhead, {threads} thread(s): Python call {py * 1e3:.3f} ms, C++ loop {core * 1e3:.3f} ms: "
              f"ratio {ratio:.4f} ({(ratio - 1) * 100:+.2f} %)")
    other = wrinkles.Topology(positions, indices)
    frames_a = [(positions + rng.normal(0, 0.05, positions.shape)).astype(np.float32) for _ in range(2)]
    frames_b = [(positions + rng.normal(0, 0.05, positions.shape)).astype(np.float32) for _ in range(2)]
    ratio, alone, together = overlap(topology, other, frames_a, frames_b, repeats)
    print(f"overlap: one thread {alone:.3f} s; two threads on two topologies {together:.3f} s for twice the frames: "
          f"ratio {ratio:.2f} (1.0: fully parallel, 2.0: serialised) on {cores} cores")


if __name__ == "__main__":
    main()
