"""Distances, the swept check, planning and the GpuChecker through the module."""
import json

import numpy as np
import pytest

import manipcd
from conftest import random_configurations, run_cli, write_configs_csv


def test_distances_equal_the_cli(cli, tmp_path, scenarios, seed):
    robot, scene, checker = scenarios["scene1"]
    dq = manipcd.DistanceQuery(robot, scene)
    Q = random_configurations(robot, 30, np.random.default_rng(seed))
    write_configs_csv(tmp_path / "q.csv", robot, Q)
    code, _, err = run_cli(cli, "check", "--scene", "scene1", "--configs", str(tmp_path / "q.csv"),
                           "--distance", "--quiet", "--json", str(tmp_path / "d.json"))
    assert code == 0, err
    for step in json.loads((tmp_path / "d.json").read_text())["steps"]:
        d = dq.compute(np.array(step["q"]))
        where = f"seed {seed} step {step['step']}"
        assert min(d.min_obstacle, d.min_self) == pytest.approx(step["distance"]["min"], abs=1e-12), where
        links = step["distance"]["links"]
        assert len(links) == len(d.per_link), where
        for rec, row in zip(d.per_link, links):
            assert checker.link_names[rec["link"]] == row["link"], where
            assert rec["distance"] == pytest.approx(row["distance"], abs=1e-12), where
            assert checker.obstacle_names[rec["obstacle"]] == row["obstacle"], where
            assert rec["sample"] == row["sample"], where


def test_distance_sign_agrees_with_the_verdict(scenarios, seed):
    robot, scene, checker = scenarios["scene2"]
    dq = manipcd.DistanceQuery(robot, scene)
    for q in random_configurations(robot, 50, np.random.default_rng(seed)):
        obstacle_hit = checker.check(q, method="points", self_collision=False).colliding
        assert obstacle_hit == (dq.compute(q, self_collision=False).min_obstacle <= 0.0)


def test_swept_check(scenarios, seed):
    robot, _, checker = scenarios["scene1"]
    Q = random_configurations(robot, 200, np.random.default_rng(seed))
    verdicts = checker.check_batch(Q, method="points")
    free, hit = Q[~verdicts], Q[verdicts]
    assert len(free) and len(hit)
    # A motion that ends in collision is colliding; a motion that stays put is what check says.
    assert checker.check_motion(free[0], hit[0], method="points").colliding
    r = checker.check_motion(free[0], free[0], method="points")
    assert r.pieces == 0 and r.configurations_checked == 1
    # The batch of motions equals the motions one at a time, with the same delta.
    A, B = free[:10], np.roll(free[:10], 1, axis=0)
    many = checker.check_motions(A, B, method="points", delta=0.005)
    assert len(many) == 10
    for a, b, m in zip(A, B, many):
        one = checker.check_motion(a, b, method="points", delta=0.005)
        assert (one.colliding, one.pieces) == (m.colliding, m.pieces)
        if one.colliding:
            assert one.first_colliding_t == m.first_colliding_t
    with pytest.raises(manipcd.Error, match="^Q_to: 9 rows for the 10 rows of Q_from$"):
        checker.check_motions(A, B[:9])
    with pytest.raises(manipcd.Error, match="^q_b: joint"):
        checker.check_motion(A[0], np.full(robot.dof, np.nan))


def test_plan_returns_a_checked_path(scenarios, seed):
    robot, scene, checker = scenarios["scene1"]
    Q = random_configurations(robot, 200, np.random.default_rng(seed))
    free = Q[~checker.check_batch(Q, method="points")]
    # The free configuration nearest to the start: one RRTConnect reaches well within time_s (two
    # random ones may lie in different free components of the cell).
    start = free[0]
    goal = free[1:][np.argmin(np.linalg.norm(free[1:] - start, axis=1))]
    r = manipcd.plan(checker, start, goal, time_s=5.0, seed=seed % 1000 + 1, method="points")
    assert r.solved, f"seed {seed}"
    path = r.path
    assert path.ndim == 2 and path.shape[1] == robot.dof and len(path) >= 2
    np.testing.assert_array_equal(path[0], start)
    np.testing.assert_array_equal(path[-1], goal)
    assert len(r.edges) == len(path) - 1 and not any(e.colliding for e in r.edges)
    for a, b in zip(path[:-1], path[1:]):
        assert not checker.check_motion(a, b, method="points", delta=r.delta).colliding
    hit = Q[checker.check_batch(Q, method="points")][0]
    with pytest.raises(manipcd.Error, match="goal"):
        manipcd.plan(checker, start, hit, time_s=1.0, method="points")
    with pytest.raises(manipcd.Error, match="^time_s"):
        manipcd.plan(checker, start, goal, time_s=0.0)


def test_gpu_checker_same_batch_call(scenarios, seed, capfd):
    robot, scene, checker = scenarios["scene3"]
    capfd.readouterr()
    gpu = manipcd.GpuChecker(robot, scene)
    err = capfd.readouterr().err
    if not gpu.uses_gpu:
        # The fallback says so once, on one line, and the CPU answers.
        assert len(err.strip().splitlines()) == 1 and "CPU" in err, err
        assert gpu.status
    Q = random_configurations(robot, 500, np.random.default_rng(seed))
    cpu_v, cpu_pairs = checker.check_batch(Q, method="points", return_pairs=True)
    v, pairs = gpu.check_batch(Q, method="points", return_pairs=True)
    assert v.shape == (len(Q),) and v.dtype == np.bool_
    flips = int((v != cpu_v).sum())
    # Exact on the CPU fallback; on a device the float kernel may flip a sample within 1e-5 m.
    assert flips == 0 if not gpu.uses_gpu else flips <= len(Q) // 100
    same = v == cpu_v
    for f in ("link", "obstacle", "other_link"):
        if not gpu.uses_gpu:
            np.testing.assert_array_equal(pairs[f][same], cpu_pairs[f][same])
    np.testing.assert_array_equal(gpu.check_batch(Q, method="points"), v)
    # The default method is the C++ Request's, as for Checker; the CPU answers what the device
    # does not run, with the CPU's verdicts.
    if not gpu.uses_gpu:
        np.testing.assert_array_equal(gpu.check_batch(Q), checker.check_batch(Q))
        np.testing.assert_array_equal(gpu.check_batch(Q, method="lp"), checker.check_batch(Q, method="lp"))
    assert capfd.readouterr().err == ""  # one warning in all, at construction
    with pytest.raises(manipcd.Error, match="^Q: dtype int64"):
        gpu.check_batch(np.zeros((2, robot.dof), dtype=np.int64))


def test_gpu_checker_float32_rows_auto_and_pinning(scenarios, seed, capfd):
    robot, scene, checker = scenarios["scene2"]
    gpu = manipcd.GpuChecker(robot, scene)
    capfd.readouterr()
    Q = random_configurations(robot, 400, np.random.default_rng(seed))
    # float32 rows are read in place and decided as their float64 widening.
    Q32 = np.ascontiguousarray(Q.astype(np.float32))
    copies = manipcd._batch_copies()
    v32, pairs32 = gpu.check_batch(Q32, return_pairs=True)
    assert manipcd._batch_copies() == copies, "a float32 C-contiguous batch must not be converted"
    ref_v, ref_pairs = checker.check_batch(Q32.astype(np.float64), return_pairs=True)
    np.testing.assert_array_equal(v32, ref_v)
    for f in ("link", "obstacle", "other_link"):
        np.testing.assert_array_equal(pairs32[f], ref_pairs[f])
    # A bad float32 row is named, as a float64 one is.
    bad = Q32.copy()
    bad[7, 2] = np.nan
    with pytest.raises(manipcd.Error, match=r"^Q\[7\]"):
        gpu.check_batch(bad)
    # check_batch_auto: the same answers as the CPU Checker whichever side the crossover picks.
    np.testing.assert_array_equal(gpu.check_batch_auto(Q), checker.check_batch(Q))
    x = gpu.crossover()
    assert set(x) == {"min_batch", "sizes", "cpu_us", "gpu_us", "how"}
    assert x["how"]
    assert len(x["sizes"]) == len(x["cpu_us"]) == len(x["gpu_us"])
    if not gpu.uses_gpu:
        assert x["min_batch"] is None and x["sizes"] == []
    # HostPin: pinned rows give the same verdicts; without a device nothing is pinned.
    buf = np.ascontiguousarray(Q)
    pin = manipcd.HostPin(buf)
    assert pin.pinned == gpu.uses_gpu, pin.why
    if not pin.pinned:
        assert pin.why
    np.testing.assert_array_equal(gpu.check_batch(buf), checker.check_batch(Q))
    with pytest.raises(manipcd.Error, match="C-contiguous"):
        manipcd.HostPin(Q[:, ::2])


def _cloud_scenario(tmp_path, robot_scene, points, radius):
    """A scene of the same robot with one point cloud `points`, written to an .xyz file (for an
    empty frame one point 100 m away, which no link reaches: a file without points, or a scene
    without obstacles, is refused): the checker an updated one must equal."""
    xyz = tmp_path / "frame.xyz"
    np.savetxt(xyz, points if len(points) else np.full((1, 3), 100.0), fmt="%.17g")
    yaml = tmp_path / "frame.yaml"
    srdf = f"srdf: {robot_scene.robot_srdf}\n" if robot_scene.robot_srdf else ""
    yaml.write_text(f"name: frame\nrobot: {robot_scene.robot_urdf}\n{srdf}obstacles:\n"
                    f"  - name: scan\n    pointcloud: {{file: {xyz}, radius: {radius}}}\n")
    return manipcd.load_scenario(str(yaml))


@pytest.mark.parametrize("kind", ["Checker", "GpuChecker"])
def test_update_point_cloud_equals_a_fresh_checker(tmp_path, seed, kind, capfd):
    robot, scene = manipcd.load_scenario("table_scan")
    checker = getattr(manipcd, kind)(robot, scene)
    capfd.readouterr()
    rng = np.random.default_rng(seed)
    Q = random_configurations(robot, 1500, rng)
    (cloud,) = scene.obstacle_names
    for frame, n in enumerate([3000, 0, 800]):
        pts = np.column_stack([rng.uniform(0.2, 0.7, n), rng.uniform(-0.4, 0.4, n), rng.uniform(0.0, 0.5, n)])
        # By name on even frames, by index on odd ones; a transposed (non-contiguous) array too.
        checker.update_point_cloud(cloud if frame % 2 == 0 else 0, pts if frame != 2 else pts.T.copy().T)
        _, fresh_scene = _cloud_scenario(tmp_path, scene, pts, 0.003)
        ref = manipcd.Checker(robot, fresh_scene)
        for method in ("exact", "points"):
            v = checker.check_batch(Q, method=method)
            np.testing.assert_array_equal(v, ref.check_batch(Q, method=method), err_msg=f"seed {seed} frame {frame}")
        for q in Q[:40]:
            a, b = checker.check(q, contacts="all"), ref.check(q, contacts="all")
            assert bool(a) == bool(b) and len(a.contacts) == len(b.contacts), f"seed {seed} frame {frame}"
    # Bad input: one-line errors, the checker unchanged.
    before = checker.check_batch(Q)
    bad = np.zeros((10, 3))
    bad[4, 1] = np.nan
    with pytest.raises(manipcd.Error, match=r"point 4 of the point cloud is not finite"):
        checker.update_point_cloud(cloud, bad)
    with pytest.raises(manipcd.Error, match=r"^points: expected an \(N, 3\) array of points, got shape \(10, 2\)"):
        checker.update_point_cloud(cloud, np.zeros((10, 2)))
    with pytest.raises(manipcd.Error, match=r"no obstacle named 'table'"):
        checker.update_point_cloud("table", np.zeros((1, 3)))
    with pytest.raises(manipcd.Error, match=r"no obstacle 3"):
        checker.update_point_cloud(3, np.zeros((1, 3)))
    with pytest.raises(manipcd.Error, match=r"dtype int64 is not a floating-point type"):
        checker.update_point_cloud(cloud, np.zeros((1, 3), dtype=np.int64))
    np.testing.assert_array_equal(checker.check_batch(Q), before)


def test_update_point_cloud_refuses_a_box_and_a_running_query(scenarios, seed):
    robot, scene, checker = scenarios["scene1"]
    with pytest.raises(manipcd.Error, match=r"is not a point cloud"):
        checker.update_point_cloud(0, np.zeros((1, 3)))
    import threading
    robot, scene = manipcd.load_scenario("table_scan")
    c = manipcd.Checker(robot, scene)
    Q = random_configurations(robot, 400000, np.random.default_rng(seed))
    t = threading.Thread(target=lambda: c.check_batch(Q, threads=1))
    t.start()
    try:
        # The batch takes about a second on one core; it must still be running here.
        for _ in range(200):
            if c._busy():
                break
            threading.Event().wait(0.005)
        assert c._busy() and t.is_alive(), "the batch ended before the update could be tried"
        with pytest.raises(manipcd.Error, match=r"a query of this checker is running on another thread"):
            c.update_point_cloud(0, np.zeros((5, 3)))
    finally:
        t.join()
    c.update_point_cloud(0, np.zeros((5, 3)))  # after it, fine
