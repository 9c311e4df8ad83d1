// A robot description: links, joints, the link polyhedra (OBBs) and the self-collision pair set I.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "manipcd/core/types.h"
#include "manipcd/geometry/obb.h"

namespace manipcd {

/// URDF "continuous" joints load as kRevolute with limits (-inf, +inf); floating and planar joints
/// are rejected.
enum class JointType { kFixed, kRevolute, kPrismatic };

/// One joint of the kinematic tree. Angles in radians, lengths in metres.
struct Joint {
  std::string name;
  JointType type = JointType::kFixed;
  int parent_link = -1;  ///< index into RobotModel::links
  int child_link = -1;
  Iso3 X_PJ = Iso3::Identity();  ///< joint frame J in the parent link frame P (URDF <origin>)
  Vec3 axis_J = Vec3::UnitZ();   ///< unit axis in J
  double lower = 0.0, upper = 0.0;
  int dof = -1;  ///< index into the configuration vector q; -1 for fixed joints
};

/// A visual mesh attached to a link (for rendering and for method IV-A's link surface points).
struct LinkMesh {
  std::filesystem::path file;
  Iso3 X_LM = Iso3::Identity();
  Vec3 scale = Vec3::Ones();
};

struct Link {
  std::string name;
  int parent_joint = -1;  ///< -1 for the root
  std::vector<LinkMesh> visuals;
  /// The link's polyhedron (an OBB in the link frame L), from the link's <collision> elements:
  /// a single <box> is taken as it is (with its <origin>); cylinders and spheres stand for their
  /// bounding boxes; a mesh, or several elements, get one OBB fitted (fitEnclosingObb) around
  /// all mesh vertices and box corners. A URDF without any <collision> element is taken as
  /// visual-only and its links get OBBs fitted to their visuals the same way; otherwise a link
  /// without <collision> (e.g. the RV-2F-Q's base) has no OBB and is never tested.
  std::optional<Obb> obb_L;
  /// When the OBB was fitted: its volume over the volume of the convex hull of the fitted points
  /// (>= 1); 0 when it is a single <collision><box>.
  double obb_fit_volume_ratio = 0.0;
};

/// A loaded robot. Links are ordered depth-first from the root, so that every parent precedes
/// its children; siblings follow the order of their joints in the URDF file. Joints are ordered
/// like their child links, and so are the configuration entries (dofJoints()).
class RobotModel {
 public:
  /// Loads a URDF (urdfdom). Mesh file names may be relative to the URDF, absolute, file://...
  /// or package://NAME/...: resolved against `package_root` when given (as package_root/NAME/...,
  /// or package_root/... when package_root itself is named NAME), else against the nearest
  /// directory named NAME at or above the URDF's directory (or named NAME next to one of them).
  /// Every referenced mesh must exist; stored paths are absolute.
  /// Self-collision set I: with `srdf`, all pairs of collision links except those its
  /// <disable_collisions link1= link2=> elements name (MoveIt's convention: the SRDF lists the
  /// adjacent pairs too; pairs naming a link without geometry are accepted and have no effect);
  /// without, all pairs of collision links that are not adjacent, i.e. more than one movable
  /// joint apart (fixed joints weld links together). Throws Error naming the file (with the row
  /// for XML syntax errors and bad SRDF elements) on a missing or malformed file, an invalid
  /// URDF, an unsupported joint type, a missing or unreadable mesh, or an unknown SRDF link.
  static RobotModel loadUrdf(const std::filesystem::path& urdf,
                             const std::optional<std::filesystem::path>& srdf = std::nullopt,
                             const std::optional<std::filesystem::path>& package_root = std::nullopt);

  const std::string& name() const { return name_; }
  const std::vector<Link>& links() const { return links_; }
  const std::vector<Joint>& joints() const { return joints_; }
  int numDof() const { return static_cast<int>(dof_joints_.size()); }
  /// Joint index for each configuration entry, in URDF tree order.
  const std::vector<int>& dofJoints() const { return dof_joints_; }
  int linkIndex(const std::string& name) const;  ///< -1 if absent
  int jointIndex(const std::string& name) const;  ///< -1 if absent

  /// Indices of links that carry an OBB, in link order: the polyhedra P^(i) of the paper.
  const std::vector<int>& collisionLinks() const { return collision_links_; }
  /// The self-collision set I as pairs of link indices (first < second).
  const std::vector<std::pair<int, int>>& selfCollisionPairs() const { return self_pairs_; }
  /// Replaces I (e.g. from a scene file); pairs are put in (smaller, larger) order, sorted and
  /// deduplicated. Throws Error, leaving I unchanged, if a pair names a link out of range, a link
  /// twice or a link without geometry.
  void setSelfCollisionPairs(std::vector<std::pair<int, int>> pairs);

  /// Throws Error naming `source` (and row, when > 0) when q has the wrong size, a non-finite
  /// entry or an entry outside the joint limits, e.g.
  /// "traj.csv:14: joint j3 = 3.2 rad is outside [0, 2.79253]". With `clamp` it clamps
  /// out-of-limit values onto the limit instead (non-finite values still throw). Values within
  /// 1e-9 of a limit (text round-off) are always snapped onto it.
  void checkConfiguration(std::vector<double>& q, const std::string& source, int row,
                          bool clamp) const;

  /// Source URDF path (mesh paths are resolved already).
  const std::filesystem::path& urdfPath() const { return urdf_path_; }

 private:
  std::string name_;
  std::filesystem::path urdf_path_;
  std::vector<Link> links_;
  std::vector<Joint> joints_;
  std::vector<int> dof_joints_;
  std::vector<int> collision_links_;
  std::vector<std::pair<int, int>> self_pairs_;
};

/// n configurations drawn uniformly within the joint limits (a joint without finite limits in
/// [-pi, pi]), row-major (n x numDof()), the same sequence for the same seed on one standard
/// library: the benchmarks' and the GPU calibration's random workload.
std::vector<double> randomConfigurations(const RobotModel& robot, std::size_t n, std::uint64_t seed);

}  // namespace manipcd
