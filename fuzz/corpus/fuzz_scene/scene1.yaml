# scene1.yaml
# Reconstruction of scene 1 of the paper (section V): two boxes, 2 x 602 = 1204 mesh points.
# Units: metres, radians unless *_deg. Robot base at the origin, z up. Format: docs/scene-format.md.
name: scene1
robot: ../robots/rv2fq/rv2fq.urdf
srdf: ../robots/rv2fq/rv2fq.srdf
trajectory: ../trajectories/scene1.csv
# The paper's subdivision: every edge cut into n = 10 segments (602 points per box).
sampling: {subdivisions: 10}
obstacles:
  # A low block in front of the robot, reached when the arm bends down towards +x.
  - name: block
    pose: {xyz: [0.45, 0, 0.1]}
    box: {size: [0.25, 0.3, 0.2]}
  # A wall cabinet at shoulder height on the right (-y), hit by a J1 sweep with J2 tilted.
  - name: cabinet
    pose: {xyz: [0, -0.42, 0.45], rpy_deg: [0, 0, 20]}
    box: {size: [0.3, 0.18, 0.24]}
