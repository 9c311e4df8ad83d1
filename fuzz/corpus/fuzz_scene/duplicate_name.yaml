name: dup
obstacles:
  - name: crate
    pose: {xyz: [0.4, 0, 0]}
    box: {size: [0.1, 0.1, 0.1]}
  - name: crate
    pose: {xyz: [-0.4, 0, 0]}
    box: {size: [0.1, 0.1, 0.1]}
