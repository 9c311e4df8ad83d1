#!/usr/bin/env python3
"""Replay a scene's trajectory as `manipcd run` does (contacts.jsonl, summary.json, frames/,
contact_sheet.png under OUT), then build a contact sheet of our own from numpy frames:
manipcd.render() of the first, the first colliding, the deepest and the last step, tiled 2 x 2
into OUT/numpy_sheet.ppm (binary PPM, no imaging package needed).

    PYTHONPATH=build/python python3 examples/python/replay_contact_sheet.py [scene] [out]
"""
import json
import sys
from pathlib import Path

import numpy as np

import manipcd


def write_ppm(path, img):
    h, w, _ = img.shape
    with open(path, "wb") as f:
        f.write(b"P6\n%d %d\n255\n" % (w, h))
        f.write(np.ascontiguousarray(img, dtype=np.uint8).tobytes())


def main():
    scene_name = sys.argv[1] if len(sys.argv) > 1 else "scene2"
    out = Path(sys.argv[2] if len(sys.argv) > 2 else "out-python")
    report = manipcd.replay(scene_name, out_dir=out, engine="checker", size=(480, 360), every=10)
    print(f"replayed {report['steps']} steps of {report['trajectory']}: "
          f"{report['colliding_steps']} colliding, first contact at step "
          f"{report['first_contact_step']}, deepest {-1000 * report['deepest_depth']:.1f} mm "
          f"at step {report['deepest_contact_step']}")
    if report["render_note"]:
        print("note:", report["render_note"])
    print(f"wrote {out}/contacts.jsonl, {out}/summary.json, {report['frames_written']} frames, "
          f"{out}/contact_sheet.png")
    if not manipcd.rendering_available():
        return
    robot, scene = manipcd.load_scenario(scene_name)
    checker = manipcd.Checker(robot, scene)
    steps = [json.loads(line) for line in (out / "contacts.jsonl").read_text().splitlines()]
    keys = [0, report["first_contact_step"], report["deepest_contact_step"], len(steps) - 1]
    tiles = []
    for k in keys:
        q = np.array(steps[max(k, 0)]["q"])
        result = checker.check(q, contacts="all")  # the default method, every contact
        tiles.append(manipcd.render(robot, scene, q, size=(320, 240), result=result))
    sheet = np.vstack([np.hstack(tiles[:2]), np.hstack(tiles[2:])])
    write_ppm(out / "numpy_sheet.ppm", sheet)
    print(f"wrote {out}/numpy_sheet.ppm ({sheet.shape[1]}x{sheet.shape[0]}, steps {keys})")


if __name__ == "__main__":
    main()
