name: sizes
obstacles:
  - name: ok
    box: {size: [0.1, 0.1, 0.1]}
  - name: flat
    box: {size: [0.1, 0, 0.1]}
