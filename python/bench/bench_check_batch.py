#!/usr/bin/env python3
"""Overhead of the Python module over the C++ library, same process, same machine:
  - Checker.check_batch on N random configurations against the C++ Checker::checkBatch on the
    same array (timed in C++ by the module's _time_check_batch helper), median of R runs each;
  - the per-call overhead of Checker.check: a Python loop of single checks against the C++ time
    per configuration of a one-thread checkBatch.

    PYTHONPATH=build/python /usr/bin/python3 python/bench/bench_check_batch.py [N] [R] [threads]
"""
import statistics
import sys
import time

import numpy as np

import manipcd


def median_seconds(fn, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main():
    n = int(float(sys.argv[1])) if len(sys.argv) > 1 else 100_000
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    threads = int(sys.argv[3]) if len(sys.argv) > 3 else 0
    method = manipcd.DEFAULT_METHOD
    print(f"manipcd {manipcd.__version__}, method {method}, N = {n}, median of {repeats}, "
          f"threads {threads or 'all'}")
    print(f"{'scene':8} {'C++ checkBatch':>15} {'check_batch':>12} {'ratio':>6} "
          f"{'C++ per q':>10} {'check() per q':>14} {'overhead':>9}")
    for name in ("scene1", "scene2", "scene3"):
        robot, scene = manipcd.load_scenario(name)
        checker = manipcd.Checker(robot, scene)
        lo = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
        hi = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
        Q = lo + (hi - lo) * np.random.default_rng(7).random((n, robot.dof))
        checker.check_batch(Q[:1000], threads=threads)  # warm caches and the point index
        cpp = statistics.median(checker._time_check_batch(Q, method, threads, repeats))
        py = median_seconds(lambda: checker.check_batch(Q, method=method, threads=threads), repeats)
        # Single calls: 20,000 configurations, one thread on both sides.
        q1 = Q[:20_000]
        cpp1 = statistics.median(checker._time_check_batch(q1, method, 1, repeats)) / len(q1)
        rows = list(q1)
        py1 = median_seconds(lambda: [checker.check(q, method=method) for q in rows], repeats) / len(q1)
        print(f"{name:8} {cpp * 1e3:12.1f} ms {py * 1e3:9.1f} ms {py / cpp:6.3f} "
              f"{cpp1 * 1e6:7.2f} us {py1 * 1e6:11.2f} us {(py1 - cpp1) * 1e6:6.2f} us")


if __name__ == "__main__":
    main()
