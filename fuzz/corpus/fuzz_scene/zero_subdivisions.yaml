name: sampling
sampling: {subdivisions: 0}
obstacles:
  - name: a
    box: {size: [0.1, 0.1, 0.1]}
