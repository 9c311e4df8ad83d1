# meshes.yaml
# Non-convex mesh obstacles for the RV-2F-Q (issue 12): a closed U-shaped prism (a solid: a link
# inside it collides) in front of the robot and an open one (its top face missing: a surface
# only) on its left, plus a thin plate that the paper's sampled method can miss.
# Units: metres, radians unless *_deg. Format: docs/scene-format.md.
# Meshes: scripts/gen_mesh_scene.py.
name: meshes
robot: ../robots/rv2fq/rv2fq.urdf
srdf: ../robots/rv2fq/rv2fq.srdf
trajectory: ../trajectories/scene1.csv
sampling: {subdivisions: 6}
obstacles:
  - name: u_closed
    pose: {xyz: [0.42, 0, 0.2]}
    mesh: {file: meshes/u_closed.obj}
  - name: u_open
    pose: {xyz: [0, 0.42, 0.3], rpy_deg: [0, 0, 90]}
    mesh: {file: meshes/u_open.obj}
  - name: plate
    pose: {xyz: [0, -0.42, 0.45], rpy_deg: [0, 0, 20]}
    box: {size: [0.3, 0.01, 0.24]}
