name: shapes
obstacles:
  - name: nothing
    pose: {xyz: [0.4, 0, 0]}
