# A valid scene exercising every obstacle kind and option (used by test_scene_loader).
name: mixed
robot: robot/arm.urdf
trajectory: ../trajectories/mixed.csv
sampling: {subdivisions: 4}
self_collision_pairs:
  - [link1, link3]
  - [link2, link5]
obstacles:
  - name: crate
    pose: {xyz: [0.4, 0.1, 0.05], rpy_deg: [0, 0, 30]}
    box: {size: [0.2, 0.1, 0.1]}
  - name: tilted
    pose: {xyz: [-0.3, 0.2, 0.4], rpy: [0.3, -0.2, 1.1]}
    box: {size: [0.1, 0.12, 0.08]}
    sampling: {spacing: 0.011}
  - name: octahedron
    pose: {xyz: [0, -0.4, 0.3]}
    convex:
      # An interior point and an edge midpoint: not hull corners, must be dropped.
      vertices: [[0.1, 0, 0], [-0.1, 0, 0], [0, 0.1, 0], [0, -0.1, 0], [0, 0, 0.1], [0, 0, -0.1],
                 [0.01, 0.02, 0.0], [0.05, 0.05, 0]]
  - name: cube_hull
    pose: {xyz: [0.3, -0.3, 0.2]}
    convex:
      vertices: [[-0.05, -0.05, -0.05], [0.05, -0.05, -0.05], [-0.05, 0.05, -0.05], [0.05, 0.05, -0.05],
                 [-0.05, -0.05, 0.05], [0.05, -0.05, 0.05], [-0.05, 0.05, 0.05], [0.05, 0.05, 0.05]]
    sampling: {subdivisions: 10}
  - name: sprinkled
    pose: {xyz: [0.0, 0.45, 0.2]}
    box: {size: [0.1, 0.1, 0.1]}
    sampling: {method: uniform, count: 500, seed: 7}
