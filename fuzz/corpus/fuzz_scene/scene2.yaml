# scene2.yaml
# Reconstruction of scene 2 of the paper (section V): 30 small boxes (shelf, floor cluster, two
# stacks, hanging rows), 30 x 602 = 18060 mesh points.
# Units: metres, radians unless *_deg. Robot base at the origin, z up. Format: docs/scene-format.md.
name: scene2
robot: ../robots/rv2fq/rv2fq.urdf
srdf: ../robots/rv2fq/rv2fq.srdf
trajectory: ../trajectories/scene2.csv
# The paper's subdivision: every edge cut into n = 10 segments (602 points per box).
sampling: {subdivisions: 10}
obstacles:
  # Front shelf (+x): 3 levels x 3 columns, lower levels resting on z = 0, 0.25, 0.5.
  - name: shelf_00
    pose: {xyz: [0.45, -0.16, 0.0335]}
    box: {size: [0.083, 0.071, 0.067]}
  - name: shelf_01
    pose: {xyz: [0.45, 0, 0.053]}
    box: {size: [0.098, 0.086, 0.106]}
  - name: shelf_02
    pose: {xyz: [0.45, 0.16, 0.034]}
    box: {size: [0.063, 0.09, 0.068]}
  - name: shelf_10
    pose: {xyz: [0.45, -0.16, 0.29]}
    box: {size: [0.09, 0.118, 0.08]}
  - name: shelf_11
    pose: {xyz: [0.45, 0, 0.298]}
    box: {size: [0.104, 0.126, 0.096]}
  - name: shelf_12
    pose: {xyz: [0.45, 0.16, 0.293]}
    box: {size: [0.128, 0.063, 0.086]}
  - name: shelf_20
    pose: {xyz: [0.45, -0.16, 0.5665]}
    box: {size: [0.07, 0.068, 0.133]}
  - name: shelf_21
    pose: {xyz: [0.45, 0, 0.547]}
    box: {size: [0.073, 0.101, 0.094]}
  - name: shelf_22
    pose: {xyz: [0.45, 0.16, 0.5395]}
    box: {size: [0.098, 0.064, 0.079]}
  # Floor cluster on the left (+y): 2 rows x 4.
  - name: left_00
    pose: {xyz: [-0.24, 0.36, 0.036], rpy_deg: [0, 0, 25]}
    box: {size: [0.098, 0.08, 0.072]}
  - name: left_01
    pose: {xyz: [-0.08, 0.36, 0.0315], rpy_deg: [0, 0, 10]}
    box: {size: [0.075, 0.067, 0.063]}
  - name: left_02
    pose: {xyz: [0.08, 0.36, 0.0425], rpy_deg: [0, 0, -15]}
    box: {size: [0.056, 0.071, 0.085]}
  - name: left_03
    pose: {xyz: [0.24, 0.36, 0.0595]}
    box: {size: [0.101, 0.07, 0.119]}
  - name: left_10
    pose: {xyz: [-0.24, 0.5, 0.037], rpy_deg: [0, 0, 25]}
    box: {size: [0.086, 0.062, 0.074]}
  - name: left_11
    pose: {xyz: [-0.08, 0.5, 0.0275], rpy_deg: [0, 0, -15]}
    box: {size: [0.08, 0.117, 0.055]}
  - name: left_12
    pose: {xyz: [0.08, 0.5, 0.0425], rpy_deg: [0, 0, 25]}
    box: {size: [0.074, 0.075, 0.085]}
  - name: left_13
    pose: {xyz: [0.24, 0.5, 0.0345]}
    box: {size: [0.055, 0.057, 0.069]}
  # Two stacks of three on the right (-y).
  - name: stack_00
    pose: {xyz: [0.12, -0.42, 0.06]}
    box: {size: [0.074, 0.119, 0.12]}
  - name: stack_01
    pose: {xyz: [0.12, -0.42, 0.1685]}
    box: {size: [0.128, 0.09, 0.097]}
  - name: stack_02
    pose: {xyz: [0.12, -0.42, 0.246]}
    box: {size: [0.072, 0.102, 0.058]}
  - name: stack_10
    pose: {xyz: [-0.16, -0.45, 0.0335]}
    box: {size: [0.074, 0.124, 0.067]}
  - name: stack_11
    pose: {xyz: [-0.16, -0.45, 0.1075]}
    box: {size: [0.097, 0.131, 0.081]}
  - name: stack_12
    pose: {xyz: [-0.16, -0.45, 0.203]}
    box: {size: [0.108, 0.132, 0.11]}
  # Two hanging rows behind the robot (-x).
  - name: back_low_0
    pose: {xyz: [-0.42, -0.21, 0.35]}
    box: {size: [0.067, 0.075, 0.072]}
  - name: back_low_1
    pose: {xyz: [-0.42, -0.07, 0.35]}
    box: {size: [0.103, 0.107, 0.059]}
  - name: back_low_2
    pose: {xyz: [-0.42, 0.07, 0.35]}
    box: {size: [0.061, 0.064, 0.064]}
  - name: back_low_3
    pose: {xyz: [-0.42, 0.21, 0.35]}
    box: {size: [0.079, 0.085, 0.066]}
  - name: back_high_0
    pose: {xyz: [-0.42, -0.13, 0.58]}
    box: {size: [0.05, 0.075, 0.072]}
  - name: back_high_1
    pose: {xyz: [-0.42, 0, 0.58]}
    box: {size: [0.084, 0.107, 0.091]}
  - name: back_high_2
    pose: {xyz: [-0.42, 0.13, 0.58]}
    box: {size: [0.081, 0.087, 0.091]}
