name: shapes
obstacles:
  - name: both
    box: {size: [0.1, 0.1, 0.1]}
    convex: {vertices: [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]}
