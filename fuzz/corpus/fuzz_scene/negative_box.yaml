name: sizes
obstacles:
  - name: inverted
    box:
      size: [0.1, 0.1, -0.1]
