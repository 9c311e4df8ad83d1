name: types
obstacles:
  - name: a
    pose:
      xyz: [0.5, 0]
    box: {size: [0.1, 0.1, 0.1]}
