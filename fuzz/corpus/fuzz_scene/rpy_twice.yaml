name: pose
obstacles:
  - name: a
    pose: {rpy: [0, 0, 1], rpy_deg: [0, 0, 90]}
    box: {size: [0.1, 0.1, 0.1]}
