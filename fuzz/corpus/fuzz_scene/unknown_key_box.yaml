name: typo
obstacles:
  - name: a
    box: {sise: [0.1, 0.1, 0.1]}
