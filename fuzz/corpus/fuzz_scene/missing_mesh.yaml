name: mesh
obstacles:
  - name: ghost
    mesh:
      file: no_such_mesh.stl
