name: mesh
obstacles:
  - name: a
    mesh: {file: cube.obj, scale: -1}
