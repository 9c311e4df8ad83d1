// A robot description: links, joints, the link polyhedra (OBBs) and the self-collision pair set I.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "manipcd/core/types.h"
#include "manipcd/geometry/obb.h"

namespace manipcd {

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
  /// The link's polyhedron (an OBB in the link frame L), from <collision><box> or fitted to the
  /// collision/visual meshes. Links without geometry have none and are never tested.
  std::optional<Obb> obb_L;
  /// When the OBB was fitted to a mesh: its volume over the mesh hull volume; 0 otherwise.
  double obb_fit_volume_ratio = 0.0;
};

/// A loaded robot. Links are ordered so that every parent precedes its children.
class RobotModel {
 public:
  /// Loads a URDF (urdfdom). Mesh file names may be relative to the URDF or package://NAME/...
  /// (resolved against `package_root` when given, else the URDF's parent directories). If
  /// `srdf` is given, its <disable_collisions> pairs are removed from the self-collision set;
  /// otherwise the set is all pairs of geometry-carrying links that are not adjacent (share a
  /// joint, skipping fixed joints). Throws Error naming the file on any problem.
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
  /// Replaces I (e.g. from a scene file). Throws Error if a pair names a link without geometry.
  void setSelfCollisionPairs(std::vector<std::pair<int, int>> pairs);

  /// Throws Error naming `source` (and row) when q has the wrong size, a non-finite entry or an
  /// entry outside the joint limits; with `clamp` it clamps out-of-limit values instead.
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

}  // namespace manipcd
