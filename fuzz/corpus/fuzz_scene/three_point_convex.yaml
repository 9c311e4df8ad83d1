name: few
obstacles:
  - name: triangle
    convex:
      vertices: [[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0]]
