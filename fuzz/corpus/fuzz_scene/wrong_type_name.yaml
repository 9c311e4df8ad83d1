name: types
obstacles:
  - name: [a, b]
    box: {size: [0.1, 0.1, 0.1]}
