name: dup
obstacles:
  - name: crate
    box: {size: [0.1, 0.1, 0.1]}
    box: {size: [0.2, 0.2, 0.2]}
