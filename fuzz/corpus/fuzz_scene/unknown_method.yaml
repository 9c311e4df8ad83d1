name: sampling
sampling: {method: poisson, count: 10}
obstacles:
  - name: a
    box: {size: [0.1, 0.1, 0.1]}
