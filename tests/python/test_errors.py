"""Bad input raises manipcd.Error (a ValueError) with the CLI's one-line message: the input
classes of the CLI's bad-input catalogue (tests/sim/test_bad_inputs.cpp) that reach the module,
each compared with the line the CLI prints for the same file, and the array classes of the
module's own boundary. Never a crash."""
from pathlib import Path

import numpy as np
import pytest

import manipcd
from conftest import cli_error

DATA = Path(__file__).resolve().parents[1] / "data"
ARM = DATA / "robots" / "three_joint_arm.urdf"
BOX = "obstacles:\n  - name: b\n    pose: {xyz: [0.5, 0, 0]}\n    box: {size: [0.1, 0.1, 0.1]}\n"
URDF_HEAD = ('<robot name="r"><link name="a"><collision><geometry><box size="0.1 0.1 0.1"/>'
             '</geometry></collision></link><link name="b"><collision><geometry><box size="0.1 '
             '0.1 0.1"/></geometry></collision></link>')


def scene_for(urdf, srdf=None):
    return f"robot: {urdf}\n" + (f"srdf: {srdf}\n" if srdf else "") + BOX


def mesh_scene(file):
    return f"obstacles:\n  - name: m\n    mesh: {{file: {file}, convex: false}}\n"


# (input class, files written into the row's directory, text the message must contain)
FILE_ROWS = [
    ("urdf truncated", {"s.yaml": scene_for("r.urdf"), "r.urdf": URDF_HEAD[:120]}, "r.urdf"),
    ("urdf missing file", {"s.yaml": scene_for("nosuch.urdf")}, "nosuch.urdf"),
    ("urdf empty file", {"s.yaml": scene_for("r.urdf"), "r.urdf": ""}, "r.urdf"),
    ("urdf unsupported joint type",
     {"s.yaml": scene_for("r.urdf"),
      "r.urdf": URDF_HEAD + '<joint name="j" type="floating"><parent link="a"/><child link="b"/>'
                            '</joint></robot>'}, "floating"),
    ("srdf unknown link", {"s.yaml": scene_for(ARM, DATA / "robots" / "unknown_link.srdf")},
     "unknown link"),
    ("srdf missing file", {"s.yaml": scene_for(ARM, "gone.srdf")}, "SRDF file not found"),
    ("yaml truncated", {"s.yaml": "obstacles:\n  - name: a\n    box: {size: [1, 2"},
     "YAML syntax error"),
    ("yaml empty file", {"s.yaml": ""}, "scene file is empty"),
    ("yaml wrong type", {"s.yaml": "obstacles:\n  - name: a\n    box: {size: [big, 1, 1]}\n"},
     "must be a number"),
    ("yaml NaN", {"s.yaml": "obstacles:\n  - name: a\n    box: {size: [.nan, 1, 1]}\n"},
     "must be finite"),
    ("yaml zero-volume box", {"s.yaml": "obstacles:\n  - name: a\n    box: {size: [1, 1, 0]}\n"},
     "box size must be positive"),
    ("yaml unknown key",
     {"s.yaml": "obstacles:\n  - name: a\n    box: {size: [1, 1, 1], colour: red}\n"},
     "unknown key 'colour'"),
    ("yaml 10M-point scene",
     {"s.yaml": "obstacles:\n  - name: a\n    box: {size: [1, 1, 1]}\n"
                "    sampling: {subdivisions: 1300}\n"}, "above the limit of 5000000"),
    ("scene self_collision_pairs unknown link",
     {"s.yaml": "self_collision_pairs: [[link1, nosuchlink]]\n" +
                scene_for("{assets}/robots/rv2fq/rv2fq.urdf")}, "unknown link 'nosuchlink'"),
    ("mesh missing file", {"s.yaml": mesh_scene("gone.stl")}, "not found"),
    ("mesh empty file", {"s.yaml": mesh_scene("m.stl"), "m.stl": ""}, "m.stl"),
    ("mesh garbage", {"s.yaml": mesh_scene("m.obj"), "m.obj": "\x7f\x01garbage\xff\n"}, "m.obj"),
]


@pytest.mark.parametrize("files,text", [r[1:] for r in FILE_ROWS], ids=[r[0] for r in FILE_ROWS])
def test_file_errors_carry_the_cli_message(cli, tmp_path, files, text):
    for name, content in files.items():
        content = content.replace("{assets}", str(manipcd.assets_dir()))
        (tmp_path / name).write_text(content, encoding="latin-1")
    scene = tmp_path / "s.yaml"
    expected = cli_error(cli, "info", "--scene", str(scene))
    assert text in expected
    with pytest.raises(manipcd.Error) as e:
        manipcd.load_scenario(scene)
    assert str(e.value) == expected
    assert isinstance(e.value, ValueError)
    # The two-step API fails on the same file with the same line.
    with pytest.raises(manipcd.Error) as e2:
        s = manipcd.load_scene(scene)
        manipcd.Checker(manipcd.Robot.from_urdf(s.robot_urdf, s.robot_srdf), s)
    assert str(e2.value) == expected


def test_missing_scene_and_unknown_builtin(cli, tmp_path):
    expected = cli_error(cli, "info", "--scene", str(tmp_path / "nosuch.yaml"))
    with pytest.raises(manipcd.Error, match="scene file not found") as e:
        manipcd.load_scene(tmp_path / "nosuch.yaml")
    assert str(e.value) == expected
    expected = cli_error(cli, "info", "--scene", "scene9")
    with pytest.raises(manipcd.Error) as e:
        manipcd.load_scene("scene9")
    assert str(e.value) == expected


def test_robot_from_urdf_missing_file(tmp_path):
    with pytest.raises(manipcd.Error, match="nosuch.urdf"):
        manipcd.Robot.from_urdf(tmp_path / "nosuch.urdf")


@pytest.fixture(scope="module")
def world():
    robot, scene = manipcd.load_scenario("scene1")
    return robot, manipcd.Checker(robot, scene)


CSV_ROWS = [
    ("NaN", 0, float("nan")),
    ("inf", 1, float("inf")),
    ("huge value", 0, 1e308),
    ("outside the limits", 2, 3.2),
]


@pytest.mark.parametrize("joint,value", [r[1:] for r in CSV_ROWS], ids=[r[0] for r in CSV_ROWS])
def test_configuration_values_carry_the_cli_problem(cli, tmp_path, world, joint, value):
    robot, checker = world
    q = np.zeros(robot.dof)
    q[2] = 0.2
    q[joint] = value
    csv = tmp_path / "t.csv"
    csv.write_text(",".join(robot.joint_names) + "\n" + ",".join(repr(v) for v in q) + "\n")
    cli_line = cli_error(cli, "check", "--quiet", "--scene", "scene1", "--trajectory", str(csv))
    problem = cli_line.split(": ", 1)[1]  # the CLI names the file and line, we the argument
    with pytest.raises(manipcd.Error) as e:
        checker.check(q)
    assert str(e.value) == "q: " + problem
    Q = np.zeros((4, robot.dof))
    Q[3] = q
    with pytest.raises(manipcd.Error) as e:
        checker.check_batch(Q)
    assert str(e.value) == "Q[3]: " + problem


def test_wrong_size_configuration(world):
    robot, checker = world
    with pytest.raises(manipcd.Error, match="configuration has 5 values but robot '.*' has 6 joints"):
        checker.check(np.zeros(robot.dof - 1))
    with pytest.raises(manipcd.Error, match=r"^q: expected 6 joint values, got shape \(2, 6\)$"):
        checker.check(np.zeros((2, robot.dof)))
    with pytest.raises(manipcd.Error, match="^q: expected 6 joint values"):
        checker.check("abc")
    checker.check([0, 0, 0.2, 0, 0, 0])  # a sequence of numbers is fine


@pytest.mark.parametrize("bad,message", [
    (np.zeros((3, 5)), r"^Q: expected an \(N, 6\) array, got shape \(3, 5\)$"),
    (np.zeros(6), r"^Q: expected an \(N, 6\) array, got shape \(6,\)$"),
    (np.zeros((2, 3, 6)), r"^Q: expected an \(N, 6\) array, got shape \(2, 3, 6\)$"),
    (np.zeros((3, 6), dtype=np.int64), "^Q: dtype int64 is not a floating-point type"),
    (np.zeros((3, 6), dtype=bool), "^Q: dtype bool is not a floating-point type"),
    (np.zeros((3, 6), dtype=complex), "^Q: dtype complex128 is not a floating-point type"),
    (np.zeros((3, 6), dtype=object), "^Q: dtype object is not a floating-point type"),
    ([[0.0] * 6] * 3, "^Q: expected an \\(N, 6\\) array of float64 configurations, got a list object$"),
], ids=["columns", "1-D", "3-D", "int", "bool", "complex", "object", "list"])
def test_bad_batch_arrays(world, bad, message):
    _, checker = world
    with pytest.raises(manipcd.Error, match=message):
        checker.check_batch(bad)
    with pytest.raises(manipcd.Error, match=message):
        checker.batch_input(bad)


def test_bad_options_carry_the_cli_message(cli, world):
    robot, checker = world
    q = np.zeros(robot.dof)
    q[2] = 0.2
    with pytest.raises(manipcd.Error) as e:
        checker.check(q, method="magic")
    assert str(e.value) == cli_error(cli, "check", "--quiet", "--method", "magic")
    with pytest.raises(manipcd.Error) as e:
        checker.check(q, margin=float("nan"))
    assert str(e.value) == cli_error(cli, "check", "--quiet", "--margin", "nan")
    with pytest.raises(manipcd.Error) as e:
        checker.check_batch(np.zeros((2, robot.dof)), margin=-1.0)
    assert "margin must be a finite value >= 0" in str(e.value)
    with pytest.raises(manipcd.Error) as e:
        checker.check(q, method="lp", certified=True)
    assert str(e.value) == cli_error(cli, "check", "--quiet", "--method", "lp", "--certified")
    with pytest.raises(manipcd.Error, match="^contacts: 'some' is not none, per_pair or all$"):
        checker.check(q, contacts="some")
    with pytest.raises(manipcd.Error, match="^threads: must be >= 0"):
        checker.check_batch(np.zeros((2, robot.dof)), threads=-1)
