# table_scan.yaml
# A cluttered table seen by a depth camera (issue 15): the obstacle is the scan itself, a point
# cloud, with no mesh or solid behind it. Methods exact and points (and certified mode) give one
# verdict on it; lp and link-points refuse it. The scan: scripts/gen_cloud_scene.py.
# Units: metres, radians unless *_deg. Format: docs/scene-format.md.
name: table_scan
robot: ../robots/rv2fq/rv2fq.urdf
srdf: ../robots/rv2fq/rv2fq.srdf
trajectory: ../trajectories/table_scan.csv
obstacles:
  # 5 mm voxels keep one measured point per cell; 3 mm balls close the gaps between
  # neighbouring points of the scan a little (a link box must come within 3 mm of a point).
  - name: table_scan
    pointcloud: {file: clouds/table_scan.ply, voxel: 0.005, radius: 0.003}
