#!/usr/bin/env python3
"""Include check of the layer rules (issue 14), beside the per-stage CMake targets, which cannot
stop a system header (<GL/osmesa.h> compiles anywhere). Every #include line of the library's
folders is checked against the stages the file's stage may use:

  core -> geometry -> robot -> scene -> collision -> gpu (cuda/) -> bullet_ext (src/bullet)
       -> ompl (src/ompl) -> render (render/) -> sim (sim/, cuda/bench: the tools, unchecked)

A file may include public headers "manipcd/<stage>/..." of its own stage and those below, its own
stage's private headers ("<folder>/...", bare names in cuda/), and the internals of the stage
right below where PRIVATE_USES says so (all downward: scene uses geometry's mesh-reader client
for point-cloud files, collision scene's point-cloud grid, gpu and bullet_ext collision's
kernels). Third-party headers belong to one stage each: Bullet to bullet_ext, OMPL
to ompl, GL/PNG to render, CUDA to cuda/ sources (never a public header), assimp to the mesh
reader helper, CLI11/nlohmann_json to sim. cuda/ parses no files (no <fstream>, yaml, XML).
Prints every violation as file:line and exits 1 if there is one. Usage: check-layers.py [root]
"""
import pathlib
import re
import sys

ORDER = ["core", "geometry", "robot", "scene", "collision", "gpu", "bullet_ext", "ompl", "render"]
RANK = {s: i for i, s in enumerate(ORDER)}
# Public header directory (include/manipcd/<dir>) of each stage.
HEADER_DIR = {s: s for s in ORDER}
HEADER_DIR["bullet_ext"] = "bullet"
HEADER_DIR.pop("render")
STAGE_OF_HEADER_DIR = {d: s for s, d in HEADER_DIR.items()}
# Private header prefix of each stage (as included), and whose private headers a stage may use.
PRIVATE = {"core": "core/", "geometry": "geometry/", "robot": "robot/", "scene": "scene/",
           "collision": "collision/", "bullet_ext": "bullet/", "ompl": "ompl/", "render": "render/"}
PRIVATE_USES = {"scene": ["geometry"], "collision": ["scene"], "gpu": ["collision"],
                "bullet_ext": ["collision"]}

# Third-party headers: (pattern, stages allowed to include it).
THIRD_PARTY = [
    (r"^(btBullet|Bullet|LinearMath/|BulletCollision/|BulletDynamics/)", {"bullet_ext"}),
    (r"^ompl/", {"ompl"}),
    (r"^(GL/|png\.h)", {"render"}),
    (r"^(cuda|cub/|thrust/|vector_functions|vector_types|device_)", {"gpu-source"}),
    (r"^assimp/", {"mesh-reader"}),
    (r"^(CLI/|nlohmann/)", set()),
    (r"^yaml-cpp/", {"scene"}),
    (r"^(urdf|tinyxml)", {"robot"}),
    (r"^(libqhull|Qhull)", {"geometry"}),
]
NO_FILE_PARSING = {"gpu"}  # cuda/ parses no files
PARSING_HEADERS = re.compile(r"^(fstream|yaml-cpp/|urdf|tinyxml|assimp/)")

# Known exceptions still to be removed (issue 14): none left (camera files moved to sim/).
EXCEPTIONS = set()

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def stage_of(rel: str):
    parts = rel.split("/")
    if parts[0] == "include" and len(parts) > 2 and parts[1] == "manipcd":
        return STAGE_OF_HEADER_DIR.get(parts[2]), True
    if parts[0] == "src" and len(parts) > 1:
        return {"bullet": "bullet_ext"}.get(parts[1], parts[1]), False
    if parts[0] == "cuda":
        return (None if len(parts) > 1 and parts[1] == "bench" else "gpu"), False
    if parts[0] == "render":
        return "render", False
    return None, False


def check(root: pathlib.Path):
    problems = []
    files = [p for d in ("include", "src", "cuda", "render") for p in (root / d).rglob("*")
             if p.suffix in {".h", ".hpp", ".cpp", ".cu", ".cuh"} and p.is_file()]
    for path in sorted(files):
        rel = path.relative_to(root).as_posix()
        stage, public = stage_of(rel)
        if stage is None:
            continue
        if stage not in RANK:
            problems.append(f"{rel}: in no known stage")
            continue
        tags = {stage}
        if stage == "gpu" and not public:
            tags.add("gpu-source")
        if rel.startswith("src/geometry/mesh_reader/") and "assimp_reader" in rel or \
                rel == "src/geometry/mesh_reader/main.cpp":
            tags.add("mesh-reader")
        for no, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            kind, name = m.groups()
            where = f"{rel}:{no}: #include {kind}{name}{'>' if kind == '<' else chr(34)}"
            if (rel, name) in EXCEPTIONS:
                print(f"check-layers: known exception (issue 14): {where}", file=sys.stderr)
                continue
            if kind == '"':
                if name.startswith("manipcd/"):
                    target = STAGE_OF_HEADER_DIR.get(name.split("/")[1])
                    if target is None or RANK[target] > RANK[stage]:
                        problems.append(f"{where}: stage {stage} may not use {target or name}")
                    continue
                owner = next((s for s, pre in PRIVATE.items() if name.startswith(pre)), None)
                if owner is not None:
                    if owner != stage and owner not in PRIVATE_USES.get(stage, []):
                        problems.append(f"{where}: private header of stage {owner}")
                    elif public:
                        problems.append(f"{where}: a public header includes a private one")
                    continue
                if "/" not in name and stage == "gpu" and not public:
                    continue  # cuda/'s own headers
                problems.append(f"{where}: not a header of a stage {stage} may use")
                continue
            for pattern, allowed in THIRD_PARTY:
                if re.match(pattern, name) and not (tags & allowed):
                    problems.append(f"{where}: stage {stage} may not include this third-party header")
            if stage in NO_FILE_PARSING and PARSING_HEADERS.match(name):
                problems.append(f"{where}: cuda/ parses no files")
    return problems


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).parent.parent)
    problems = check(root.resolve())
    for p in problems:
        print(p)
    if problems:
        print(f"check-layers: {len(problems)} include(s) break the layer rules", file=sys.stderr)
        return 1
    print("check-layers: every include follows the layer rules")
    return 0


if __name__ == "__main__":
    sys.exit(main())
