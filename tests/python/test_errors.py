"""Bad input raises manipcd.Error (a ValueError) with the CLI's one-line message: the input
classes of the CLI's bad-input catalogue (tests/sim/test_bad_inputs.cpp) that reach the module,
each compared with the line the CLI prints for the same file, and the array classes of the
module's own boundary. Never a crash."""
import json
from pathlib import Path

import numpy as np
import pytest

import manipcd
from conftest import cli_error, random_configurations, run_cli, write_configs_csv

DATA = Path(__file__).resolve().parents[1] / "data"
ARM = DATA / "robots" / "three_joint_arm.urdf"
BOX = "obstacles:\n  - name: b\n    pose: {xyz: [0.5, 0, 0]}\n    box: {size: [0.1, 0.1, 0.1]}\n"
URDF_HEAD = ('<robot name="r"><link name="a"><collision><geometry><box size="0.1 0.1 0.1"/>'
             '</geometry></collision></link><link name="b"><collision><geometry><box size="0.1 '
             '0.1 0.1"/></geometry></collision></link>')
FLAT_OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n"
L_SHAPE_OBJ = ("v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\n"
               "v 0 0 1\nv 2 0 1\nv 2 1 1\nv 1 1 1\nv 1 2 1\nv 0 2 1\n"
               "f 1 3 2\nf 1 4 3\nf 1 6 4\nf 4 6 5\nf 7 8 9\nf 7 9 10\nf 7 10 12\nf 10 11 12\n"
               "f 1 2 8\nf 1 8 7\nf 2 3 9\nf 2 9 8\nf 3 4 10\nf 3 10 9\n"
               "f 4 5 11\nf 4 11 10\nf 5 6 12\nf 5 12 11\nf 6 1 7\nf 6 7 12\n")
COLLADA_HEAD = (
    '<?xml version="1.0"?>\n'
    '<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">\n'
    '<library_geometries><geometry id="g"><mesh>\n'
    '<source id="p"><float_array id="pa" count="12">0 0 0 1 0 0 0 1 0 0 0 1</float_array>\n'
    '<technique_common><accessor source="#pa" count="4" stride="3"><param name="X" '
    'type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>'
    '</accessor></technique_common></source>\n'
    '<vertices id="v"><input semantic="POSITION" source="#p"/></vertices>\n'
    '<triangles count="4"><input semantic="VERTEX" source="#v" offset="0"/>')
COLLADA_TAIL = (
    "</triangles>\n</mesh></geometry></library_geometries>\n"
    '<library_visual_scenes><visual_scene id="s"><node><instance_geometry url="#g"/></node>'
    "</visual_scene></library_visual_scenes>\n"
    '<scene><instance_visual_scene url="#s"/></scene>\n</COLLADA>\n')


def scene_for(urdf, srdf=None):
    return f"robot: {urdf}\n" + (f"srdf: {srdf}\n" if srdf else "") + BOX


def mesh_scene(file, convex=False):
    return f"obstacles:\n  - name: m\n    mesh: {{file: {file}, convex: {str(convex).lower()}}}\n"


def one_link_urdf(geometry):
    return ('<robot name="r"><link name="a"><collision><geometry>' + geometry +
            '</geometry></collision></link><link name="b"><collision><geometry><box size="0.1 '
            '0.1 0.1"/></geometry></collision></link><joint name="j" type="revolute"><parent '
            'link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" '
            'effort="1" velocity="1"/></joint></robot>\n')


def arm_scene(srdf):
    return scene_for(ARM, srdf)


def urdf_joint(name, kind, parent, child, extra=""):
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'{extra}</joint>')


REVOLUTE = '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>'
PLY_BROKEN = ("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float "
              "y\nprope`ty float z\nelement face 4\nproperty list uchar int vertex_indices\n"
              "end_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\nt ascii "
              "1.0\nelement vertex 4\nproperty float x\nproperty float y\nprope`ty float "
              "z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n0 0 "
              "0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n3 1 2 3\n")

# Every scene-file row of the CLI's catalogue (tests/sim/test_bad_inputs.cpp, same names and
# files): (input class, files written into the row's directory, text the message must contain).
# {data} is tests/data, {assets} the built-in assets. The module loads these files through the
# same loaders, so each must fail with the CLI's line. The catalogue's CSV rows reach the module
# through replay(trajectory=...) (CSV_FILE_ROWS below), its output rows through replay(out_dir=).
FILE_ROWS = [
    # ---- URDF ----
    ("urdf truncated", {"s.yaml": scene_for("r.urdf"), "r.urdf": URDF_HEAD[:120]}, "malformed XML"),
    ("urdf missing file", {"s.yaml": scene_for("nosuch.urdf")}, "URDF file not found"),
    ("urdf wrong type (text as a number)",
     {"s.yaml": scene_for("r.urdf"), "r.urdf": one_link_urdf('<box size="big 0.1 0.1"/>')},
     "invalid URDF"),
    ("urdf NaN size",
     {"s.yaml": scene_for("r.urdf"), "r.urdf": one_link_urdf('<box size="nan 0.1 0.1"/>')},
     "invalid URDF: Unable to parse component [nan]"),
    ("urdf inf size",
     {"s.yaml": scene_for("r.urdf"), "r.urdf": one_link_urdf('<box size="inf 0.1 0.1"/>')},
     "invalid URDF: Unable to parse component [inf]"),
    ("urdf huge size",
     {"s.yaml": scene_for("r.urdf"), "r.urdf": one_link_urdf('<box size="1e300 1e300 1e300"/>')},
     "too large"),
    ("urdf zero-volume OBB",
     {"s.yaml": scene_for("r.urdf"), "r.urdf": one_link_urdf('<box size="0.1 0.1 0"/>')},
     "zero or negative size"),
    ("urdf degenerate (flat) mesh",
     {"s.yaml": scene_for("r.urdf"), "r.urdf": one_link_urdf('<mesh filename="flat.obj"/>'),
      "flat.obj": FLAT_OBJ}, "link 'a'"),
    ("urdf missing mesh",
     {"s.yaml": scene_for("r.urdf"), "r.urdf": one_link_urdf('<mesh filename="gone.stl"/>')},
     "not found"),
    ("urdf unknown child link",
     {"s.yaml": scene_for("r.urdf"), "r.urdf": URDF_HEAD + urdf_joint("j", "fixed", "a", "ghost") + "</robot>"},
     "invalid URDF"),
    ("urdf unsupported joint type", {"s.yaml": scene_for("{data}/robots/floating_joint.urdf")},
     "not supported"),
    ("urdf zero joint axis",
     {"s.yaml": scene_for("r.urdf"),
      "r.urdf": URDF_HEAD + urdf_joint("j", "revolute", "a", "b", REVOLUTE.replace("0 0 1", "0 0 0")) +
                "</robot>"}, "zero axis"),
    ("urdf inverted limits",
     {"s.yaml": scene_for("r.urdf"),
      "r.urdf": URDF_HEAD + urdf_joint("j", "revolute", "a", "b",
                                  REVOLUTE.replace('lower="-1" upper="1"', 'lower="1" upper="-1"')) +
                "</robot>"}, "not an interval"),
    ("urdf joint whose parent is its child",
     {"s.yaml": scene_for("r.urdf"),
      "r.urdf": URDF_HEAD + urdf_joint("j", "revolute", "b", "b", REVOLUTE) + "</robot>"},
     "joint 'j': link 'b' is both its parent and its child"),
    ("urdf link with two parent joints (a cycle)",
     {"s.yaml": scene_for("r.urdf"),
      "r.urdf": URDF_HEAD + '<link name="c"/>' + urdf_joint("j", "fixed", "a", "b") +
                urdf_joint("k", "fixed", "b", "c") + urdf_joint("l", "fixed", "c", "b") + "</robot>"},
     "joint 'l': link 'b' is already the child of another joint"),
    ("urdf joint cycle without a root",
     {"s.yaml": scene_for("r.urdf"),
      "r.urdf": URDF_HEAD + urdf_joint("j", "fixed", "a", "b") + urdf_joint("k", "fixed", "b", "a") + "</robot>"},
     "joints form a cycle through link 'a'"),
    ("urdf empty file", {"s.yaml": scene_for("r.urdf"), "r.urdf": ""}, "r.urdf"),
    # ---- SRDF ----
    ("srdf truncated",
     {"s.yaml": arm_scene("r.srdf"),
      "r.srdf": '<robot name="three_joint_arm"><disable_collisions link1="base"'}, "malformed XML"),
    ("srdf unknown link", {"s.yaml": arm_scene(DATA / "robots" / "unknown_link.srdf")},
     "unknown link"),
    ("srdf wrong root element", {"s.yaml": arm_scene("r.srdf"), "r.srdf": '<robt name="x"/>'},
     "root element must be <robot>"),
    ("srdf missing attribute",
     {"s.yaml": arm_scene("r.srdf"),
      "r.srdf": '<robot name="x"><disable_collisions link1="base"/></robot>'},
     "needs link1 and link2"),
    ("srdf missing file", {"s.yaml": arm_scene("gone.srdf")}, "SRDF file not found"),
    # ---- scene YAML ----
    ("yaml truncated", {"s.yaml": "obstacles:\n  - name: a\n    box: {size: [1, 2"},
     "YAML syntax error"),
    ("yaml empty file", {"s.yaml": ""}, "scene file is empty"),
    ("yaml wrong type", {"s.yaml": "obstacles:\n  - name: a\n    box: {size: [big, 1, 1]}\n"},
     "must be a number"),
    ("yaml not a mapping", {"s.yaml": "- just\n- a list\n"}, "must be a mapping"),
    ("yaml NaN", {"s.yaml": "obstacles:\n  - name: a\n    box: {size: [.nan, 1, 1]}\n"},
     "must be finite"),
    ("yaml inf",
     {"s.yaml": "obstacles:\n  - name: a\n    pose: {xyz: [.inf, 0, 0]}\n    box: {size: [1, 1, 1]}\n"},
     "must be finite"),
    ("yaml huge box", {"s.yaml": "obstacles:\n  - name: a\n    box: {size: [1e300, 1e300, 1e300]}\n"},
     "too large"),
    ("yaml huge integer",
     {"s.yaml": "sampling: {subdivisions: 99999999999999999999}\nobstacles:\n  - name: a\n"
                "    box: {size: [1, 1, 1]}\n"}, "subdivisions must be an integer"),
    ("yaml zero-volume box", {"s.yaml": "obstacles:\n  - name: a\n    box: {size: [1, 1, 0]}\n"},
     "box size must be positive"),
    ("yaml degenerate convex (flat)",
     {"s.yaml": "obstacles:\n  - name: a\n    convex: {vertices: [[0,0,0],[1,0,0],[0,1,0],[1,1,0]]}\n"},
     "flat"),
    ("yaml empty obstacle list", {"s.yaml": "obstacles: []\n"}, "obstacles list is empty"),
    ("yaml unknown link",
     {"s.yaml": "self_collision_pairs: [[link1, nosuchlink]]\n" +
                scene_for("{assets}/robots/rv2fq/rv2fq.urdf")}, "unknown link 'nosuchlink'"),
    ("yaml unknown key",
     {"s.yaml": "obstacles:\n  - name: a\n    box: {size: [1, 1, 1], colour: red}\n"},
     "unknown key 'colour'"),
    ("yaml 10M-point scene (subdivisions)",
     {"s.yaml": "obstacles:\n  - name: a\n    box: {size: [1, 1, 1]}\n    sampling: {subdivisions: 1300}\n"},
     "above the limit of 5000000"),
    ("yaml 10M-point scene (uniform count)",
     {"s.yaml": "obstacles:\n  - name: a\n    box: {size: [1, 1, 1]}\n    sampling: {count: 10000000}\n"},
     "above the limit of 5000000"),
    ("yaml 10M-point scene (tiny spacing)",
     {"s.yaml": "obstacles:\n  - name: a\n    box: {size: [1, 1, 1]}\n    sampling: {spacing: 1e-300}\n"},
     "above the limit of 5000000"),
    # ---- meshes ----
    ("mesh missing file", {"s.yaml": mesh_scene("gone.stl")}, "not found"),
    ("mesh empty file", {"s.yaml": mesh_scene("m.stl"), "m.stl": ""}, "cannot read mesh"),
    ("mesh truncated binary STL",
     {"s.yaml": mesh_scene("m.stl"), "m.stl": " " * 80 + "\x0c\x00\x00\x00" + "\x00" * 30}, "m.stl"),
    ("mesh garbage", {"s.yaml": mesh_scene("m.obj"), "m.obj": "\x7f\x01garbage\xff\n"}, "m.obj"),
    ("mesh face index out of range",
     {"s.yaml": mesh_scene("m.obj"), "m.obj": "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n"}, "m.obj"),
    ("mesh NaN vertex",
     {"s.yaml": mesh_scene("m.obj"),
      "m.obj": "v nan 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n"}, "m.obj"),
    ("mesh huge coordinates",
     {"s.yaml": mesh_scene("m.obj"),
      "m.obj": "v 0 0 0\nv 1e300 0 0\nv 0 1e300 0\nv 0 0 1e300\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"},
     "non-finite vertex"),
    ("mesh degenerate (flat)", {"s.yaml": mesh_scene("m.obj"), "m.obj": FLAT_OBJ}, "flat"),
    ("mesh non-convex where convex is required",
     {"s.yaml": mesh_scene("m.obj", convex=True), "m.obj": L_SHAPE_OBJ}, "declared convex but is not"),
    ("mesh PLY header without end_header",
     {"s.yaml": mesh_scene("m.ply"),
      "m.ply": "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float "
               "y\nproperty float z\nend_headeb\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"}, "no end_header"),
    ("mesh PLY end_header with a suffix",
     {"s.yaml": mesh_scene("m.ply"),
      "m.ply": "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nend_headerp\n0 0 0\n"},
     "no end_header"),
    ("mesh malformed OFF",
     {"s.yaml": mesh_scene("m.off"),
      "m.off": "OFF\n4 4 6\n0 0 0\n\xc41 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"},
     "m.off"),
    ("mesh PLY with a broken property (assimp post-processing abort)",
     {"s.yaml": mesh_scene("m.ply"), "m.ply": PLY_BROKEN},
     "obstacle 'm': a convex solid needs at least 4 vertices"),
    ("mesh Collada index list with a non-integer",
     {"s.yaml": mesh_scene("m.dae"),
      "m.dae": COLLADA_HEAD + "<p>0 2 1 \xda 1 3 0 3 2 1 2 3</p>" + COLLADA_TAIL},
     "m.dae:7: cannot read mesh: Collada <p> index list"),
    ("mesh zipped Collada (.zae)", {"s.yaml": mesh_scene("m.zae"), "m.zae": "PK"},
     "unsupported mesh format: zipped Collada"),
]


def write_files(directory, files):
    for name, content in files.items():
        content = content.replace("{assets}", str(manipcd.assets_dir())).replace("{data}", str(DATA))
        (directory / name).write_text(content, encoding="latin-1", newline="")


@pytest.mark.parametrize("files,text", [r[1:] for r in FILE_ROWS], ids=[r[0] for r in FILE_ROWS])
def test_file_errors_carry_the_cli_message(cli, tmp_path, files, text):
    write_files(tmp_path, files)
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


CSV_HEADER = "j1,j2,j3,j4,j5,j6\n"
# The catalogue's trajectory CSV rows: the module reads a CSV only as replay()'s trajectory, so
# each is compared with the line `manipcd run --trajectory` prints for the same file.
CSV_FILE_ROWS = [
    ("csv truncated row", CSV_HEADER + "0,0,0.2,0,0,0\n0,0,0.", "t.csv:3: row has 3 values"),
    ("csv wrong type", CSV_HEADER + "0,0,abc,0,0,0\n", "'abc' in column 3 is not a number"),
    ("csv NaN", CSV_HEADER + "nan,0,0.2,0,0,0\n", "not finite"),
    ("csv inf", CSV_HEADER + "0,inf,0.2,0,0,0\n", "not finite"),
    ("csv huge value", CSV_HEADER + "1e308,0,0.2,0,0,0\n", "is outside"),
    ("csv out of range number", CSV_HEADER + "1e999,0,0.2,0,0,0\n", "not a number"),
    ("csv unknown joint", "j1,j2,j3,j4,j5,j7\n0,0,0.2,0,0,0\n", "'j7' is not an actuated joint"),
    ("csv empty file", "", "empty file"),
    ("csv header only", CSV_HEADER, "no configurations"),
    ("csv missing file", None, "cannot open trajectory file"),
]


@pytest.mark.parametrize("content,text", [r[1:] for r in CSV_FILE_ROWS],
                         ids=[r[0] for r in CSV_FILE_ROWS])
def test_trajectory_errors_carry_the_cli_message(cli, tmp_path, content, text):
    csv = tmp_path / "t.csv"
    if content is not None:
        csv.write_text(content)
    expected = cli_error(cli, "run", "--quiet", "--no-render", "--scene", "scene1",
                         "--trajectory", str(csv), "--out", str(tmp_path / "cli"))
    assert text in expected
    with pytest.raises(manipcd.Error) as e:
        manipcd.replay("scene1", trajectory=str(csv), out_dir=tmp_path / "py", render=False)
    assert str(e.value) == expected
    assert not (tmp_path / "py" / "summary.json").exists()


# The catalogue's output rows, for replay()'s out_dir.
OUTPUT_ROWS = [
    ("output under a regular file", "/etc/passwd/out"),
    ("output unwritable (/proc)", "/proc/manipcd_out"),
]


@pytest.mark.parametrize("out", [r[1] for r in OUTPUT_ROWS], ids=[r[0] for r in OUTPUT_ROWS])
def test_output_errors_carry_the_cli_message(cli, out):
    expected = cli_error(cli, "run", "--quiet", "--no-render", "--scene", "scene1", "--out", out)
    with pytest.raises(manipcd.Error) as e:
        manipcd.replay("scene1", out_dir=out, render=False)
    assert str(e.value) == expected


def test_replay_option_values_carry_the_cli_message(cli, tmp_path):
    # The catalogue's backend row, and the run options replay() shares with `manipcd run`.
    for kw, args in (({"backend": "tpu"}, ["--backend", "tpu"]),
                     ({"engine": "magic"}, ["--engine", "magic"]),
                     ({"rate": float("nan")}, ["--rate", "nan"]),
                     ({"rate": float("inf")}, ["--rate", "inf"]),
                     ({"rate": -1.0}, ["--rate", "-1"]),
                     ({"waypoint_dt": 0.0}, ["--waypoint-dt", "0"]),
                     ({"waypoint_dt": float("inf")}, ["--waypoint-dt", "inf"])):
        expected = cli_error(cli, "run", "--quiet", "--no-render", "--out", str(tmp_path / "c"), *args)
        with pytest.raises(manipcd.Error) as e:
            manipcd.replay("scene1", out_dir=tmp_path / "p", render=False, **kw)
        assert str(e.value) == expected, kw
    with pytest.raises(manipcd.Error, match="^every: must be >= 1$"):
        manipcd.replay("scene1", out_dir=tmp_path / "p", every=0)
    with pytest.raises(manipcd.Error, match="^size: each side must be between 16 and 8192 pixels$"):
        manipcd.replay("scene1", out_dir=tmp_path / "p", size=(4000, 9000))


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


def test_checker_applies_the_scenes_self_collision_pairs(cli, tmp_path, seed):
    # The scene narrows I to one pair; the robot loaded on its own keeps its full set.
    urdf = Path(manipcd.assets_dir()) / "robots" / "rv2fq" / "rv2fq.urdf"
    (tmp_path / "s.yaml").write_text("self_collision_pairs: [[link1, link6]]\n" + scene_for(urdf))
    scene = manipcd.load_scene(tmp_path / "s.yaml")
    robot = manipcd.Robot.from_urdf(scene.robot_urdf, scene.robot_srdf)
    assert len(robot.self_collision_pairs) > 1
    checker = manipcd.Checker(robot, scene)
    assert checker.robot.self_collision_pairs == [("link1", "link6")]
    assert manipcd.load_scenario(tmp_path / "s.yaml")[0].self_collision_pairs == [("link1", "link6")]
    assert scene.load_robot().self_collision_pairs == [("link1", "link6")]
    # The CLI reports the same set for the same scene, and gives the same verdicts.
    code, out, err = run_cli(cli, "info", "--scene", str(tmp_path / "s.yaml"))
    assert code == 0, err
    assert "self-collision pair set I (1 pairs): (link1, link6)\n" in out
    Q = random_configurations(robot, 300, np.random.default_rng(seed))
    write_configs_csv(tmp_path / "q.csv", robot, Q)
    code, _, err = run_cli(cli, "check", "--scene", str(tmp_path / "s.yaml"), "--configs",
                           str(tmp_path / "q.csv"), "--quiet", "--json", str(tmp_path / "o.json"),
                           "--method", "points")
    assert code == 0, err
    steps = json.loads((tmp_path / "o.json").read_text())["steps"]
    Q = np.array([st["q"] for st in steps])
    narrowed = checker.check_batch(Q, method="points")
    assert narrowed.tolist() == [st["colliding"] for st in steps]
    (tmp_path / "t.yaml").write_text(scene_for(urdf))
    full = manipcd.Checker(robot, manipcd.load_scene(tmp_path / "t.yaml"))
    assert len(full.robot.self_collision_pairs) == len(robot.self_collision_pairs)
    wider = full.check_batch(Q, method="points")
    assert np.all(wider >= narrowed) and wider.sum() > narrowed.sum(), f"seed {seed}"
