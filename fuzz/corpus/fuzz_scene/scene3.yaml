# scene3.yaml
# Reconstruction of scene 3 of the paper (section V): 10 convex polytopes, 5240 mesh points
# (per-obstacle subdivision levels, see README.md).
# Units: metres, radians unless *_deg. Robot base at the origin, z up. Format: docs/scene-format.md.
name: scene3
robot: ../robots/rv2fq/rv2fq.urdf
srdf: ../robots/rv2fq/rv2fq.srdf
trajectory: ../trajectories/scene3.csv
# The paper's subdivision: every edge cut into n = 10 segments (602 points per box).
sampling: {subdivisions: 10}
obstacles:
  - name: hex_pillar
    pose: {xyz: [0.36, 0.3, 0], rpy_deg: [0, 0, 15]}
    convex:
      vertices: [[0.06, 0, 0],
                 [0.03, 0.052, 0],
                 [-0.03, 0.052, 0],
                 [-0.06, 0, 0],
                 [-0.03, -0.052, 0],
                 [0.03, -0.052, 0],
                 [0.06, 0, 0.25],
                 [0.03, 0.052, 0.25],
                 [-0.03, 0.052, 0.25],
                 [-0.06, 0, 0.25],
                 [-0.03, -0.052, 0.25],
                 [0.03, -0.052, 0.25]]
  - name: frustum
    pose: {xyz: [0.47, -0.08, 0]}
    convex:
      vertices: [[-0.1, -0.1, 0],
                 [-0.1, 0.1, 0],
                 [0.1, -0.1, 0],
                 [0.1, 0.1, 0],
                 [-0.05, -0.06, 0.12],
                 [-0.05, 0.06, 0.12],
                 [0.05, -0.06, 0.12],
                 [0.05, 0.06, 0.12]]
  - name: octahedron
    pose: {xyz: [0, -0.45, 0.5], rpy_deg: [0, 0, 30]}
    convex:
      vertices: [[0.07, 0, 0],
                 [-0.07, 0, 0],
                 [0, 0.07, 0],
                 [0, -0.07, 0],
                 [0, 0, 0.1],
                 [0, 0, -0.1]]
  - name: wedge
    pose: {xyz: [-0.4, -0.3, 0], rpy_deg: [0, 0, -20]}
    convex:
      vertices: [[0, 0, 0],
                 [0.2, 0, 0],
                 [0, 0, 0.12],
                 [0, 0.15, 0],
                 [0.2, 0.15, 0],
                 [0, 0.15, 0.12]]
  - name: pentagonal_prism
    pose: {xyz: [-0.32, 0.35, 0.3]}
    convex:
      vertices: [[0.07, 0, 0],
                 [0.0216, 0.0666, 0],
                 [-0.0566, 0.0411, 0],
                 [-0.0566, -0.0411, 0],
                 [0.0216, -0.0666, 0],
                 [0.07, 0, 0.15],
                 [0.0216, 0.0666, 0.15],
                 [-0.0566, 0.0411, 0.15],
                 [-0.0566, -0.0411, 0.15],
                 [0.0216, -0.0666, 0.15]]
    sampling: {subdivisions: 9}
  - name: pyramid
    pose: {xyz: [0.55, 0.22, 0], rpy_deg: [0, 0, 10]}
    convex:
      vertices: [[-0.08, -0.08, 0],
                 [0.08, -0.08, 0],
                 [0.08, 0.08, 0],
                 [-0.08, 0.08, 0],
                 [0, 0, 0.18]]
    sampling: {subdivisions: 11}
  - name: polytope_a
    pose: {xyz: [0.3, -0.35, 0.35], rpy_deg: [10, 0, 40]}
    convex:
      vertices: [[0.0452, -0.0057, 0.0622],
                 [-0.0563, 0.0391, 0.0467],
                 [0.0009, -0.0717, 0.0311],
                 [0.0544, 0.0647, 0.0156],
                 [-0.0969, -0.0198, 0],
                 [0.066, -0.0574, -0.0156],
                 [0.0026, 0.0716, -0.0311],
                 [-0.0204, -0.0574, -0.0467],
                 [0.0448, 0.0075, -0.0622]]
    sampling: {subdivisions: 9}
  - name: triangular_frustum
    pose: {xyz: [-0.48, 0.05, 0]}
    convex:
      vertices: [[0.1, 0, 0],
                 [-0.05, 0.0866, 0],
                 [-0.05, -0.0866, 0],
                 [0.05, 0, 0.1],
                 [-0.025, 0.0433, 0.1],
                 [-0.025, -0.0433, 0.1]]
  - name: tetrahedron
    pose: {xyz: [-0.05, 0.42, 0.52]}
    convex:
      vertices: [[0, 0, 0],
                 [0.15, 0, 0],
                 [0.04, 0.13, 0],
                 [0.05, 0.04, 0.14]]
    sampling: {subdivisions: 11}
  - name: polytope_b
    pose: {xyz: [0.42, 0.02, 0.55], rpy_deg: [0, 20, 0]}
    convex:
      vertices: [[0.0435, 0.0032, 0.0963],
                 [-0.0581, 0.0395, 0.0688],
                 [0.0218, -0.0805, 0.0413],
                 [0.0338, 0.0826, 0.0138],
                 [-0.0848, -0.028, -0.0138],
                 [0.0794, -0.0257, -0.0413],
                 [0.0014, 0.0702, -0.0688],
                 [-0.0209, -0.0382, -0.0963]]
