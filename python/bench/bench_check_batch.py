#!/usr/bin/env python3
"""Overhead of the Python module over the C++ library, same process, same machine:
  - Checker.check_batch on N random configurations against the C++ Checker::checkBatch on the
    same array (timed in C++ by the module's _time_check_batch helper); the two alternate R
    times, so that a change of machine load hits both; the best and the median run of each;
  - the per-call overhead of Checker.check: a Python loop of single checks against the C++ time
    per configuration of a one-thread checkBatch over the same rows;
  - the boundary's own work on the batch (Checker.batch_input: the array taken in place and every
    row checked against the joint limits), best of R: what check_batch adds besides the verdict
    array, free of the load noise of the two timings above.

    PYTHONPATH=build/python /usr/bin/python3 python/bench/bench_check_batch.py [N] [R] [threads] [method]

method: default manipcd.DEFAULT_METHOD (the C++ Request's default).
"""
import statistics
import sys
import time

import numpy as np

import manipcd


def seconds(fn):
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def main():
    n = int(float(sys.argv[1])) if len(sys.argv) > 1 else 100_000
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    threads = int(sys.argv[3]) if len(sys.argv) > 3 else 0
    method = sys.argv[4] if len(sys.argv) > 4 else manipcd.DEFAULT_METHOD
    print(f"manipcd {manipcd.__version__}, method {method}, N = {n}, {repeats} alternating runs, "
          f"threads {threads or 'all'}")
    print(f"{'scene':7} {'C++ checkBatch':>22} {'check_batch':>22} {'ratio':>13} "
          f"{'C++ per q':>10} {'check() per q':>14} {'overhead':>9} {'boundary':>9}")
    print(f"{'':7} {'best / median ms':>22} {'best / median ms':>22} {'best / median':>13} "
          f"{'':>10} {'':>14} {'':>9} {'best ms':>9}")
    for name in ("scene1", "scene2", "scene3"):
        robot, scene = manipcd.load_scenario(name)
        checker = manipcd.Checker(robot, scene)
        lo = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
        hi = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
        Q = lo + (hi - lo) * np.random.default_rng(7).random((n, robot.dof))
        checker.check_batch(Q[:1000], threads=threads)  # warm caches
        cpp, py = [], []
        for _ in range(repeats):
            cpp += checker._time_check_batch(Q, method, threads, 1)
            py.append(seconds(lambda: checker.check_batch(Q, method=method, threads=threads)))
        # Single calls: 20,000 configurations, one thread on both sides, best of R.
        q1 = Q[:20_000]
        rows = list(q1)
        cpp1, py1 = [], []
        for _ in range(repeats):
            cpp1 += checker._time_check_batch(q1, method, 1, 1)
            py1.append(seconds(lambda: [checker.check(q, method=method) for q in rows]))
        c1, p1 = min(cpp1) / len(q1), min(py1) / len(q1)
        boundary = min(seconds(lambda: checker.batch_input(Q)) for _ in range(repeats))
        print(f"{name:7} {min(cpp) * 1e3:10.1f} / {statistics.median(cpp) * 1e3:9.1f} "
              f"{min(py) * 1e3:10.1f} / {statistics.median(py) * 1e3:9.1f} "
              f"{min(py) / min(cpp):6.3f} / {statistics.median(py) / statistics.median(cpp):5.3f} "
              f"{c1 * 1e6:7.2f} us {p1 * 1e6:11.2f} us {(p1 - c1) * 1e6:6.2f} us "
              f"{boundary * 1e3:9.2f}")


if __name__ == "__main__":
    main()
