"""The module against an independent path: `manipcd check --configs FILE --json`, the CLI run as a
user runs it, on the three built-in scenes with random configurations (fresh seed per run)."""
import json

import numpy as np
import pytest

import manipcd
from conftest import SCENES, random_configurations, run_cli, write_configs_csv

# The default method (whatever the C++ Request says) and the paper's points method; the CLI gets
# the same --method so that both sides run the same method whatever either's default is.
METHODS = sorted({manipcd.DEFAULT_METHOD, "points"})


def cli_check(cli, tmp_path, scene, robot, Q, method, all_contacts=False):
    csv = tmp_path / "q.csv"
    out = tmp_path / "out.json"
    write_configs_csv(csv, robot, Q)
    args = ["check", "--scene", scene, "--configs", str(csv), "--json", str(out), "--quiet",
            "--method", method]
    if all_contacts:
        args.append("--all-contacts")
    code, _, err = run_cli(cli, *args)
    assert code == 0, err
    return json.loads(out.read_text())


def contact_rows(checker, result):
    """The result's contacts in the CLI's JSON form."""
    rows = []
    for c in result.contacts:
        row = {"link": checker.link_names[c["link"]], "point": list(c["p_W"]),
               "normal": list(c["normal_W"]), "depth": float(c["depth"])}
        if c["obstacle"] >= 0:
            row["obstacle"] = checker.obstacle_names[c["obstacle"]]
            row["sample"] = int(c["sample"])
        else:
            row["other_link"] = checker.link_names[c["other_link"]]
        rows.append(row)
    return rows


def pair_rows(checker, result):
    rows = []
    for p in result.pairs:
        row = {"link": checker.link_names[p["link"]]}
        if p["obstacle"] >= 0:
            row["obstacle"] = checker.obstacle_names[p["obstacle"]]
        else:
            row["other_link"] = checker.link_names[p["other_link"]]
        rows.append(row)
    return rows


def assert_same_contacts(py_rows, cli_rows, where):
    assert len(py_rows) == len(cli_rows), where
    for a, b in zip(py_rows, cli_rows):
        assert {k: v for k, v in a.items() if k not in ("point", "normal", "depth")} == \
               {k: v for k, v in b.items() if k not in ("point", "normal", "depth")}, where
        np.testing.assert_allclose(a["point"], b["point"], rtol=0, atol=1e-12, err_msg=where)
        np.testing.assert_allclose(a["normal"], b["normal"], rtol=0, atol=1e-12, err_msg=where)
        assert a["depth"] == pytest.approx(b["depth"], abs=1e-12), where


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("scene", SCENES)
def test_verdicts_pairs_and_contacts_equal_the_cli(cli, tmp_path, scenarios, seed, scene, method):
    robot, scene_obj, checker = scenarios[scene]
    rng = np.random.default_rng(seed)
    Q = random_configurations(robot, 150, rng)
    doc = cli_check(cli, tmp_path, scene, robot, Q, method)
    assert doc["method"] == method
    colliding = 0
    for step in doc["steps"]:
        # The CLI's own parsed values, so both sides check bit-identical configurations.
        q = np.array(step["q"])
        where = f"{scene} {method} seed {seed} step {step['step']} q={q.tolist()}"
        r = checker.check(q, method=method, contacts="per_pair")
        assert r.colliding == step["colliding"], where
        assert pair_rows(checker, r) == step["pairs"], where
        assert_same_contacts(contact_rows(checker, r), step["contacts"], where)
        colliding += r.colliding
    # Random configurations in these cells collide often and are free often: both verdicts
    # were compared, not just one.
    assert 0 < colliding < len(doc["steps"]), f"{scene}: {colliding} of {len(doc['steps'])} colliding"


def test_all_contacts_equal_the_cli(cli, tmp_path, scenarios, seed):
    robot, _, checker = scenarios["scene1"]
    Q = random_configurations(robot, 40, np.random.default_rng(seed + 1))
    doc = cli_check(cli, tmp_path, "scene1", robot, Q, "points", all_contacts=True)
    total = 0
    for step in doc["steps"]:
        r = checker.check(np.array(step["q"]), method="points", contacts="all")
        where = f"seed {seed + 1} step {step['step']}"
        assert r.colliding == step["colliding"], where
        assert_same_contacts(contact_rows(checker, r), step["contacts"], where)
        total += len(step["contacts"])
    assert total > 0


def test_scene_trajectory_equals_the_cli(cli, tmp_path, scenarios):
    # The scene's own trajectory (it ends in contact): the default trajectory path of the CLI.
    robot, scene, checker = scenarios["scene2"]
    out = tmp_path / "out.json"
    code, _, err = run_cli(cli, "check", "--scene", "scene2", "--json", str(out), "--quiet",
                           "--method", manipcd.DEFAULT_METHOD)
    assert code == 0, err
    doc = json.loads(out.read_text())
    Q = np.array([s["q"] for s in doc["steps"]])
    verdicts = checker.check_batch(Q)
    assert verdicts.tolist() == [s["colliding"] for s in doc["steps"]]
    assert verdicts.any()
