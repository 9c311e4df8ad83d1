name: pairs
self_collision_pairs:
  - [link1, link2]
  - [link3]
obstacles:
  - name: a
    box: {size: [0.1, 0.1, 0.1]}
