name: typo
obstacles:
  - name: a
    pose: {xyz: [0.5, 0, 0], rpy_degrees: [0, 0, 90]}
    box: {size: [0.1, 0.1, 0.1]}
