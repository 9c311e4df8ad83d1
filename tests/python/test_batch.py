"""check_batch: equal to a loop of single checks, the zero-copy rule for its input, and threads."""
import threading
import time

import numpy as np
import pytest

import manipcd
from conftest import SCENES, random_configurations

METHODS = sorted({manipcd.DEFAULT_METHOD, "points", "lp"})


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("scene", SCENES)
def test_batch_equals_loop_of_single_checks(scenarios, seed, scene, method):
    robot, _, checker = scenarios[scene]
    Q = random_configurations(robot, 120 if method == "lp" else 400, np.random.default_rng(seed))
    loop = np.array([checker.check(q, method=method).colliding for q in Q])
    batch = checker.check_batch(Q, method=method)
    assert batch.dtype == np.bool_ and batch.shape == (len(Q),)
    np.testing.assert_array_equal(batch, loop, err_msg=f"seed {seed}")
    np.testing.assert_array_equal(checker.check_batch(Q, method=method, threads=1), loop)
    assert 0 < loop.sum() < len(Q)


@pytest.mark.parametrize("scene", SCENES)
def test_batch_pairs_are_the_first_pairs_of_check(scenarios, seed, scene):
    robot, _, checker = scenarios[scene]
    Q = random_configurations(robot, 200, np.random.default_rng(seed))
    verdicts, pairs = checker.check_batch(Q, return_pairs=True, threads=3)
    assert pairs.shape == (len(Q),)
    for i, q in enumerate(Q):
        r = checker.check(q)
        assert verdicts[i] == r.colliding
        if r.colliding:
            first = r.pairs[0]
            assert (pairs[i]["link"], pairs[i]["obstacle"], pairs[i]["other_link"]) == \
                   (first["link"], first["obstacle"], first["other_link"]), f"row {i}, seed {seed}"
        else:
            assert pairs[i]["link"] == -1


def test_margin_and_self_collision_reach_the_batch(scenarios, seed):
    robot, _, checker = scenarios["scene1"]
    Q = random_configurations(robot, 300, np.random.default_rng(seed))
    for kw in ({"margin": 0.05}, {"self_collision": False}, {"certified": True}):
        loop = [checker.check(q, method="points", **kw).colliding for q in Q]
        assert checker.check_batch(Q, method="points", **kw).tolist() == loop, kw
    # A margin can only add collisions.
    plain = checker.check_batch(Q)
    grown = checker.check_batch(Q, margin=0.05)
    assert np.all(grown >= plain) and grown.sum() > plain.sum()


def test_empty_batch(scenarios):
    robot, _, checker = scenarios["scene1"]
    out = checker.check_batch(np.empty((0, robot.dof)))
    assert out.shape == (0,) and out.dtype == np.bool_


def test_float64_c_contiguous_is_read_in_place(scenarios, seed):
    robot, _, checker = scenarios["scene1"]
    Q = random_configurations(robot, 10, np.random.default_rng(seed))
    assert Q.dtype == np.float64 and Q.flags.c_contiguous
    used, copied = checker.batch_input(Q)
    assert copied is False
    assert used.__array_interface__["data"][0] == Q.__array_interface__["data"][0]
    assert np.shares_memory(used, Q)
    # check_batch itself makes no copy: the module counts every conversion copy it makes.
    before = manipcd._batch_copies()
    checker.check_batch(Q)
    checker.check_batch(Q, return_pairs=True)
    checker.check_batch(Q[2:7])  # a C-contiguous slice of rows is read in place too
    checker.check_batch(np.require(Q, requirements=["C"]).view())  # read-only views alike
    ro = Q.copy()
    ro.setflags(write=False)
    checker.check_batch(ro)
    assert manipcd._batch_copies() == before


@pytest.mark.parametrize("make", [
    lambda Q: Q.astype(np.float32),
    lambda Q: Q.astype(np.float16),
    lambda Q: Q.astype(np.longdouble),
    lambda Q: np.asfortranarray(Q),
    lambda Q: np.repeat(Q, 2, axis=0)[::2],
    lambda Q: Q.astype(Q.dtype.newbyteorder(">")),
], ids=["float32", "float16", "longdouble", "fortran", "strided", "big-endian"])
def test_other_float_layouts_cost_one_copy(scenarios, seed, make):
    robot, _, checker = scenarios["scene1"]
    Q64 = random_configurations(robot, 50, np.random.default_rng(seed))
    # Keep the float16 values inside the limits they are rounded toward.
    Q64 = np.clip(Q64, robot.lower + 0.01, robot.upper - 0.01)
    Q = make(Q64)
    used, copied = checker.batch_input(Q)
    assert copied is True
    assert not np.shares_memory(used, Q)
    assert used.dtype == np.float64 and used.flags.c_contiguous
    np.testing.assert_array_equal(used, np.asarray(Q, dtype=np.float64))
    reference = checker.check_batch(np.ascontiguousarray(Q, dtype=np.float64))
    before = manipcd._batch_copies()
    np.testing.assert_array_equal(checker.check_batch(Q), reference)
    assert manipcd._batch_copies() == before + 1  # exactly one copy per call


def test_value_within_round_off_of_a_limit_is_snapped_in_a_copy(scenarios):
    robot, _, checker = scenarios["scene1"]
    Q = np.zeros((2, robot.dof))
    Q[1, 2] = robot.upper[2] + 5e-10
    used, copied = checker.batch_input(Q)
    assert copied is True and used[1, 2] == robot.upper[2]
    assert Q[1, 2] == robot.upper[2] + 5e-10  # the caller's array is left alone
    # One copy, also where the input was converted already (the snap reuses the conversion).
    for q in (Q, Q.astype(np.longdouble), np.asfortranarray(Q)):
        before = manipcd._batch_copies()
        checker.check_batch(np.asarray(q))
        assert manipcd._batch_copies() == before + 1


def test_thread_safety_from_python_threads(scenarios, seed):
    robot, _, checker = scenarios["scene3"]
    Q = random_configurations(robot, 2000, np.random.default_rng(seed))
    expected = checker.check_batch(Q, threads=1)
    results, errors = {}, []

    def work(k):
        try:
            for rep in range(3):
                results[(k, rep)] = checker.check_batch(Q[k * 100:], threads=2)
        except Exception as e:  # collected so that the main thread fails with it
            errors.append(e)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    for (k, _), got in results.items():
        np.testing.assert_array_equal(got, expected[k * 100:])
    assert len(results) == 18


def test_check_batch_releases_the_gil(scenarios, seed):
    # While one thread runs a long check_batch, Python code keeps running in another. With the
    # GIL held for the whole call, this thread's loop would stall for about the call's duration.
    robot, _, checker = scenarios["scene1"]
    Q = random_configurations(robot, 100_000, np.random.default_rng(seed))
    duration = []

    def work():
        t0 = time.perf_counter()
        checker.check_batch(Q, threads=1)
        duration.append(time.perf_counter() - t0)

    t = threading.Thread(target=work)
    last = time.perf_counter()
    t.start()
    longest_stall = 0.0
    while t.is_alive():
        now = time.perf_counter()
        longest_stall = max(longest_stall, now - last)
        last = now
    t.join()
    assert longest_stall < 0.5 * duration[0], (longest_stall, duration[0])


@pytest.mark.parametrize("scene", SCENES)
def test_batch_lane_widths_agree(scenarios, seed, scene):
    robot, _, checker = scenarios[scene]
    widths, best, description = manipcd.batch_lanes()
    assert widths[0] == 1 and best in widths and description
    Q = random_configurations(robot, 1001, np.random.default_rng(seed))
    loop = np.array([checker.check(q).colliding for q in Q])
    for w in widths:
        np.testing.assert_array_equal(checker.check_batch(Q, lanes=w, threads=1), loop,
                                      err_msg=f"{w} lanes, seed {seed}")
    with pytest.raises(manipcd.Error, match="3-lane kernel"):
        checker.check_batch(Q, lanes=3)
