name: sampling
obstacles:
  - name: a
    box: {size: [0.1, 0.1, 0.1]}
    sampling: {subdivisions: 2.5}
