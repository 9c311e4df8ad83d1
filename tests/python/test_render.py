"""render() and replay(): images as numpy arrays and the same outputs as `manipcd run`."""
import json

import numpy as np
import pytest

import manipcd
from conftest import random_configurations, run_cli

needs_gl = pytest.mark.skipif(not manipcd.rendering_available(),
                              reason="no off-screen rendering (built without OSMesa)")
CONTACT_RGB = np.array([255, 0, 0], dtype=np.uint8)  # render::kContactRgb, used only by contacts


def contact_pixels(img):
    return int(np.all(img == CONTACT_RGB, axis=-1).sum())


@needs_gl
def test_render_returns_an_rgb_image_with_the_contacts(scenarios, seed):
    robot, scene, checker = scenarios["scene2"]
    # A configuration that touches an obstacle, so that there are contact markers to see.
    doc_q = None
    for q in random_configurations(robot, 500, np.random.default_rng(seed)):
        r = checker.check(q, method="points", contacts="all")
        if len(r.contacts) and (r.contacts["obstacle"] >= 0).any():
            doc_q = q
            break
    assert doc_q is not None, f"seed {seed}: no obstacle contact in 500 random configurations"
    img = manipcd.render(robot, scene, doc_q, size=(200, 150), result=r)
    assert img.shape == (150, 200, 3) and img.dtype == np.uint8
    assert contact_pixels(img) > 0
    free = np.zeros(robot.dof)
    assert not checker.check(free).colliding
    img_free = manipcd.render(robot, scene, free, size=(200, 150))
    assert contact_pixels(img_free) == 0
    assert len(np.unique(img_free.reshape(-1, 3), axis=0)) > 10  # a picture, not a blank


def test_render_bad_arguments(scenarios):
    robot, scene, _ = scenarios["scene1"]
    with pytest.raises(manipcd.Error, match="^size: each side must be between 16 and 8192"):
        manipcd.render(robot, scene, np.zeros(robot.dof), size=(8, 8))
    with pytest.raises(manipcd.Error, match="^q: "):
        manipcd.render(robot, scene, np.full(robot.dof, np.nan))
    with pytest.raises(manipcd.Error, match="^camera: unknown key 'zoom'"):
        manipcd.render(robot, scene, np.zeros(robot.dof), camera={"zoom": 2})
    with pytest.raises(manipcd.Error, match="^camera: fov must be a number$"):
        manipcd.render(robot, scene, np.zeros(robot.dof), camera={"fov": "wide"})
    with pytest.raises(manipcd.Error, match="^camera: expected None, a camera YAML path or a dict"):
        manipcd.render(robot, scene, np.zeros(robot.dof), camera=42)
    with pytest.raises(manipcd.Error, match="nosuch.yaml"):
        manipcd.render(robot, scene, np.zeros(robot.dof), camera="nosuch.yaml")


def strip_timing(step):
    return {k: v for k, v in step.items() if k != "check_us"}


@pytest.mark.parametrize("engine", ["checker", "bullet"])
def test_replay_writes_what_manipcd_run_writes(cli, tmp_path, engine):
    a, b = tmp_path / "cli", tmp_path / "py"
    code, _, err = run_cli(cli, "run", "--scene", "scene1", "--engine", engine, "--backend", "cpu",
                           "--out", str(a), "--size", "96x72", "--every", "20", "--quiet")
    assert code == 0, err
    rep = manipcd.replay("scene1", engine=engine, backend="cpu", out_dir=b, size=(96, 72), every=20)
    lines_a = (a / "contacts.jsonl").read_text().splitlines()
    lines_b = (b / "contacts.jsonl").read_text().splitlines()
    assert [strip_timing(json.loads(x)) for x in lines_a] == [strip_timing(json.loads(x)) for x in lines_b]
    assert rep["steps"] == len(lines_b) and rep["complete"]
    assert rep["verdicts"].tolist() == [json.loads(x)["colliding"] for x in lines_a]
    sa, sb = (json.loads((d / "summary.json").read_text()) for d in (a, b))
    for key in ("complete", "steps", "engine", "scene", "scene_file", "trajectory"):
        assert sa.get(key) == sb.get(key), key
    frames_a = sorted(p.name for p in (a / "frames").iterdir())
    assert frames_a == sorted(p.name for p in (b / "frames").iterdir())
    if manipcd.rendering_available():
        assert frames_a and (b / "contact_sheet.png").exists()
        for name in frames_a:  # llvmpipe is deterministic on one machine
            assert (a / "frames" / name).read_bytes() == (b / "frames" / name).read_bytes(), name
    assert rep["frames_written"] == len(frames_a)


def test_replay_bad_options_carry_the_cli_message(cli, tmp_path):
    with pytest.raises(manipcd.Error) as e:
        manipcd.replay("scene1", engine="magic", out_dir=tmp_path / "o")
    code, _, err = run_cli(cli, "run", "--engine", "magic", "--out", str(tmp_path / "o2"))
    assert code == 2 and err.strip() == "manipcd: error: " + str(e.value)
