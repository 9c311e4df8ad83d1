name: anonymous
obstacles:
  - box: {size: [0.1, 0.1, 0.1]}
