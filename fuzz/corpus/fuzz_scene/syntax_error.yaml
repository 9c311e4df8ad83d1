name: broken
obstacles:
  - name: a
    box: {size: [0.1, 0.1, 0.1}
