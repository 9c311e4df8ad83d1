#!/usr/bin/env python3
"""Batch-check random configurations of a built-in scene and print the collision rate.

    PYTHONPATH=build/python python3 examples/python/batch_collision_rate.py [scene] [count] [seed]
"""
import sys
import time

import numpy as np

import manipcd


def main():
    scene_name = sys.argv[1] if len(sys.argv) > 1 else "scene1"
    count = int(sys.argv[2]) if len(sys.argv) > 2 else 100_000
    seed = int(sys.argv[3]) if len(sys.argv) > 3 else 1
    robot, scene = manipcd.load_scenario(scene_name)
    checker = manipcd.Checker(robot, scene)
    # Uniform within the joint limits; continuous joints over one turn.
    lo = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    hi = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    Q = lo + (hi - lo) * np.random.default_rng(seed).random((count, robot.dof))
    t0 = time.perf_counter()
    colliding, pairs = checker.check_batch(Q, return_pairs=True)
    seconds = time.perf_counter() - t0
    print(f"{scene.name}: {count} random configurations of {robot.name} ({robot.dof} dof), "
          f"method {manipcd.DEFAULT_METHOD}")
    print(f"colliding: {colliding.sum()} ({100.0 * colliding.mean():.1f} %), "
          f"{seconds:.3f} s ({1e6 * seconds / count:.2f} us per configuration)")
    # What decided the colliding rows: obstacle pairs by obstacle, and self pairs.
    hit = pairs[colliding]
    for o, name in enumerate(scene.obstacle_names):
        print(f"  first hit on obstacle {name}: {(hit['obstacle'] == o).sum()}")
    print(f"  first hit a self pair: {(hit['other_link'] >= 0).sum()}")


if __name__ == "__main__":
    main()
