name: sampling
obstacles:
  - name: a
    box: {size: [0.1, 0.1, 0.1]}
    sampling: {subdivisions: 3, spacing: 0.01}
