# A mesh obstacle loaded through assimp (cube.obj: a unit cube of 12 triangles), scaled.
name: mesh
obstacles:
  - name: cube_mesh
    pose: {xyz: [0.4, 0, 0.1]}
    mesh: {file: cube.obj, scale: 0.1}
  - name: convex_mesh
    pose: {xyz: [-0.4, 0, 0.1]}
    mesh: {file: cube.obj, scale: [0.1, 0.2, 0.1], convex: true}
    sampling: {subdivisions: 2}
