name: inf
obstacles:
  - name: a
    box: {size: [.inf, 0.1, 0.1]}
