name: nan
obstacles:
  - name: a
    pose: {xyz: [.nan, 0, 0]}
    box: {size: [0.1, 0.1, 0.1]}
