# arm7_shelf.yaml
# The second robot's scene: manipcd's own 7-joint arm (assets/robots/arm7) in front of an open
# shelf of six boxes (two sides, a back, three boards). Units: metres, radians unless *_deg.
# Robot base at the origin, z up. Format: docs/scene-format.md. The default trajectory reaches
# into the middle compartment (free), lifts into the board above and swings into the left side
# (colliding); see scripts/gen_arm7_meshes.py.
name: arm7_shelf
robot: ../robots/arm7/arm7.urdf
srdf: ../robots/arm7/arm7.srdf
trajectory: ../trajectories/arm7_shelf.csv
# Boards are thin (2 cm): sample by spacing so that every face, long or short, is covered at
# about 3 cm (covering radius about 2 cm, well under the link radii of 4-8 cm).
sampling: {spacing: 0.03}
obstacles:
  - name: side_left
    pose: {xyz: [0.70, 0.41, 0.60]}
    box: {size: [0.30, 0.02, 1.10]}
  - name: side_right
    pose: {xyz: [0.70, -0.41, 0.60]}
    box: {size: [0.30, 0.02, 1.10]}
  - name: back
    pose: {xyz: [0.86, 0, 0.60]}
    box: {size: [0.02, 0.84, 1.10]}
  - name: board_low
    pose: {xyz: [0.70, 0, 0.45]}
    box: {size: [0.30, 0.80, 0.02]}
  - name: board_mid
    pose: {xyz: [0.70, 0, 0.75]}
    box: {size: [0.30, 0.80, 0.02]}
  - name: board_top
    pose: {xyz: [0.70, 0, 1.05]}
    box: {size: [0.30, 0.80, 0.02]}
