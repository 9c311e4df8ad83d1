// RobotModel: URDF through urdfdom, SRDF and XML diagnostics through TinyXML (urdfdom's own XML
// parser, so no extra dependency), link OBBs, the self-collision set I and configuration checks.
#include "manipcd/robot/robot_model.h"

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <utility>
#include <mutex>
#include <set>
#include <sstream>
#include <system_error>

#include "manipcd/core/error.h"
#include "manipcd/geometry/mesh.h"
#include "robot/srdf.h"
#include "robot/xml_input.h"

namespace manipcd {
namespace fs = std::filesystem;
namespace {

// Values read back from text files that sit on a limit may overshoot it by rounding.
constexpr double kLimitTolerance = 1e-9;

std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

/// Collects urdfdom's console messages while parsing, so that the reason for a rejected URDF
/// ends up in our one-line Error instead of on stderr. console_bridge's handler is process-wide,
/// so parses hold one mutex: concurrent loads must not see each other's messages.
class CapturedLog : public console_bridge::OutputHandler {
 public:
  CapturedLog() { console_bridge::useOutputHandler(this); }
  ~CapturedLog() override { console_bridge::restorePreviousOutputHandler(); }
  CapturedLog(const CapturedLog&) = delete;
  CapturedLog& operator=(const CapturedLog&) = delete;

  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error_.empty()) {
      first_error_ = text;
    }
  }
  const std::string& firstError() const { return first_error_; }

 private:
  std::string first_error_;
};

Iso3 toIso3(const urdf::Pose& pose) {
  Iso3 X = Iso3::Identity();
  X.translation() = Vec3(pose.position.x, pose.position.y, pose.position.z);
  Eigen::Quaterniond r(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  X.linear() = r.normalized().toRotationMatrix();
  return X;
}

/// Resolves a URDF mesh reference to an existing file or throws naming the URDF and the link.
fs::path resolveMeshPath(const std::string& uri, const fs::path& urdf,
                         const std::optional<fs::path>& package_root, const std::string& link) {
  const std::string where = "link '" + link + "': mesh '" + uri + "'";
  fs::path resolved;
  const std::string kPackage = "package://", kFile = "file://";
  if (uri.rfind(kPackage, 0) == 0) {
    const std::string rest = uri.substr(kPackage.size());
    const auto slash = rest.find('/');
    if (slash == std::string::npos || slash == 0) fail(urdf.string(), where + ": bad package URI");
    const std::string package = rest.substr(0, slash);
    const fs::path inside = rest.substr(slash + 1);
    std::error_code ec;
    if (package_root) {
      // package_root may hold the package directory or be the package directory itself.
      resolved = *package_root / package / inside;
      if (!fs::exists(resolved, ec) && package_root->filename() == package) {
        resolved = *package_root / inside;
      }
    } else {
      // Without a root, the package is the nearest directory named `package` at or above the
      // URDF's directory, or a directory of that name next to one of them.
      for (fs::path dir = urdf.parent_path(); !dir.empty(); dir = dir.parent_path()) {
        if (dir.filename() == package) {
          resolved = dir / inside;
          break;
        }
        if (fs::is_directory(dir / package, ec)) {
          resolved = dir / package / inside;
          break;
        }
        if (dir == dir.parent_path()) break;
      }
      if (resolved.empty()) {
        fail(urdf.string(), where + ": no directory named '" + package +
                                "' above the URDF (pass package_root)");
      }
    }
  } else if (uri.rfind(kFile, 0) == 0) {
    resolved = uri.substr(kFile.size());
  } else {
    resolved = fs::path(uri).is_absolute() ? fs::path(uri) : urdf.parent_path() / uri;
  }
  std::error_code ec;
  if (!fs::is_regular_file(resolved, ec)) {
    fail(urdf.string(), where + ": file '" + resolved.string() + "' not found");
  }
  const fs::path canonical = fs::weakly_canonical(resolved, ec);
  return ec ? resolved : canonical;
}

/// Everything a link's geometry elements contribute to its OBB, in the link frame L.
struct LinkGeometry {
  std::vector<Obb> boxes_L;  ///< boxes, and the bounding boxes of cylinders and spheres
  std::vector<Vec3> mesh_points_L;
  bool empty() const { return boxes_L.empty() && mesh_points_L.empty(); }
};

void addGeometry(const urdf::Geometry& geometry, const Iso3& X_LG, const std::string& link,
                 const fs::path& urdf, const std::optional<fs::path>& package_root,
                 LinkGeometry& out) {
  const std::string where = "link '" + link + "'";
  Obb box;
  box.X_FB = X_LG;
  switch (geometry.type) {
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(geometry);
      box.half_extents = 0.5 * Vec3(b.dim.x, b.dim.y, b.dim.z);
      break;
    }
    case urdf::Geometry::CYLINDER: {
      // The cylinder's own bounding box (axis along the geometry's z): exact where it matters,
      // on the flat ends, and at most 27% more volume than the cylinder.
      const auto& c = static_cast<const urdf::Cylinder&>(geometry);
      box.half_extents = Vec3(c.radius, c.radius, 0.5 * c.length);
      break;
    }
    case urdf::Geometry::SPHERE: {
      const auto& s = static_cast<const urdf::Sphere&>(geometry);
      box.half_extents = Vec3::Constant(s.radius);
      break;
    }
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(geometry);
      const fs::path file = resolveMeshPath(m.filename, urdf, package_root, link);
      const PolygonMesh mesh = loadMeshFile(file, Vec3(m.scale.x, m.scale.y, m.scale.z));
      for (const Vec3& p_G : mesh.vertices) out.mesh_points_L.push_back(X_LG * p_G);
      return;
    }
  }
  if (!box.half_extents.allFinite() || (box.half_extents.array() <= 0.0).any()) {
    fail(urdf.string(), where + ": collision geometry with zero or negative size");
  }
  if (box.half_extents.maxCoeff() > kMaxCoordinate || !box.X_FB.translation().allFinite() ||
      box.X_FB.translation().cwiseAbs().maxCoeff() > kMaxCoordinate) {
    fail(urdf.string(), where + ": collision geometry too large (beyond " + num(kMaxCoordinate) +
                            " m)");
  }
  out.boxes_L.push_back(box);
}

void fitLinkObb(Link& link, const LinkGeometry& geometry, const fs::path& urdf) {
  if (geometry.empty()) return;
  if (geometry.boxes_L.size() == 1 && geometry.mesh_points_L.empty()) {
    link.obb_L = geometry.boxes_L.front();
    return;
  }
  // Several elements or a mesh: one OBB around all of them (the paper has one polyhedron per
  // link), fitted to the box corners and mesh vertices.
  std::vector<Vec3> points_L = geometry.mesh_points_L;
  for (const Obb& box : geometry.boxes_L) {
    for (const Vec3& c : box.corners()) points_L.push_back(c);
  }
  const ObbFit fit = fitEnclosingObb(points_L, urdf.string() + ": link '" + link.name + "'");
  link.obb_L = fit.obb;
  link.obb_fit_volume_ratio = fit.volume_ratio;
}

// What the loader needs from the file before urdfdom parses it: the joints' file order and
// whether any link has <collision>, after the checks that urdfdom does not make.
struct UrdfPrescan {
  std::map<std::string, int> joint_file_order;
  bool has_collision = false;
};

// The joint graph must be a tree. urdfdom 3 accepts a joint whose parent is its own child (or
// a longer cycle): the links past it silently vanish from the tree (a 6-joint arm loaded as a
// 1-joint one), and the cycle of shared pointers it builds is leaked (found by
// fuzz/fuzz_urdf). So cycles, and links with two parents, are refused here, before urdfdom
// sees the file. parent_of: child -> (parent, row).
void checkJointCycles(const std::map<std::string, std::pair<std::string, int>>& parent_of,
                      const std::string& source) {
  for (const auto& [start, first] : parent_of) {
    std::string link = first.first;
    for (std::size_t steps = 0; steps <= parent_of.size(); ++steps) {
      if (link == start) {
        fail(source, first.second, "joints form a cycle through link '" + start + "'");
      }
      const auto up = parent_of.find(link);
      if (up == parent_of.end()) break;
      link = up->second.first;
    }
  }
}

UrdfPrescan prescanUrdf(const TiXmlDocument& doc, const std::string& source) {
  UrdfPrescan scan;
  std::map<std::string, std::pair<std::string, int>> parent_of;  // child -> (parent, row)
  // A manipulator has tens of links. The checks below, urdfdom and the self-collision set grow
  // faster than linearly with the chain: a 100,000-link chain (10 MB) did not load in minutes.
  constexpr int kMaxElements = 1000;
  int links = 0, joints = 0;
  for (const TiXmlElement* e = doc.RootElement()->FirstChildElement(); e != nullptr;
       e = e->NextSiblingElement()) {
    if ((e->ValueStr() == "link" && ++links > kMaxElements) ||
        (e->ValueStr() == "joint" && ++joints > kMaxElements)) {
      fail(source, e->Row(), "more than " + std::to_string(kMaxElements) + " " + e->ValueStr() +
                                 "s; manipcd supports at most " + std::to_string(kMaxElements));
    }
    const char* name = e->Attribute("name");
    if (e->ValueStr() == "joint" && name != nullptr) {
      scan.joint_file_order.emplace(name, static_cast<int>(scan.joint_file_order.size()));
      const TiXmlElement* parent = e->FirstChildElement("parent");
      const TiXmlElement* child = e->FirstChildElement("child");
      const char* p = parent != nullptr ? parent->Attribute("link") : nullptr;
      const char* c = child != nullptr ? child->Attribute("link") : nullptr;
      if (p != nullptr && c != nullptr) {
        if (std::string(p) == c) {
          fail(source, e->Row(), "joint '" + std::string(name) + "': link '" + c +
                                     "' is both its parent and its child");
        }
        // A link with two parent joints made urdfdom 3 crash (stack overflow).
        if (!parent_of.emplace(c, std::make_pair(std::string(p), e->Row())).second) {
          fail(source, e->Row(), "joint '" + std::string(name) + "': link '" + c +
                                     "' is already the child of another joint");
        }
      }
    }
    if (e->ValueStr() == "link" && e->FirstChildElement("collision") != nullptr) {
      scan.has_collision = true;
    }
  }
  checkJointCycles(parent_of, source);
  return scan;
}

urdf::ModelInterfaceSharedPtr parseUrdfModel(const std::string& text, const std::string& source) {
  static std::mutex parse_mutex;
  const std::lock_guard<std::mutex> lock(parse_mutex);
  CapturedLog log;
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(text);
  // urdfdom drops an element it cannot parse (e.g. <box size="nan 0.1 0.1"/>) with an error
  // message and still returns a model: the link would silently lose its collision geometry.
  if (!model || !log.firstError().empty()) {
    fail(source, "invalid URDF" + (log.firstError().empty() ? "" : ": " + log.firstError()));
  }
  return model;
}

// A link with its visual meshes and its OBB (parent_joint set, child links not yet known).
Link makeLink(const urdf::Link& ulink, int parent_joint, bool has_collision, const fs::path& urdf,
              const std::optional<fs::path>& package_root) {
  Link link;
  link.name = ulink.name;
  link.parent_joint = parent_joint;
  // OBB from the <collision> elements; a URDF with no <collision> anywhere is visual-only and
  // gets its OBBs fitted to the visuals. (A link without <collision> in a URDF that has some
  // is deliberately geometry-free, like the RV-2F-Q's base: ROS's convention.)
  LinkGeometry geometry;
  if (has_collision) {
    for (const auto& c : ulink.collision_array) {
      if (c && c->geometry) {
        addGeometry(*c->geometry, toIso3(c->origin), link.name, urdf, package_root, geometry);
      }
    }
  }
  for (const auto& v : ulink.visual_array) {
    if (!v || !v->geometry) continue;
    if (v->geometry->type == urdf::Geometry::MESH) {
      const auto& m = static_cast<const urdf::Mesh&>(*v->geometry);
      LinkMesh mesh;
      mesh.file = resolveMeshPath(m.filename, urdf, package_root, link.name);
      mesh.X_LM = toIso3(v->origin);
      mesh.scale = Vec3(m.scale.x, m.scale.y, m.scale.z);
      link.visuals.push_back(mesh);
    }
    if (!has_collision) {
      addGeometry(*v->geometry, toIso3(v->origin), link.name, urdf, package_root, geometry);
    }
  }
  fitLinkObb(link, geometry, urdf);
  return link;
}

JointType jointType(const urdf::Joint& ujoint, const std::string& source,
                    const std::string& where) {
  switch (ujoint.type) {
    case urdf::Joint::FIXED:
      return JointType::kFixed;
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS:
      return JointType::kRevolute;
    case urdf::Joint::PRISMATIC:
      return JointType::kPrismatic;
    default: {
      const char* type = ujoint.type == urdf::Joint::FLOATING ? "floating"
                         : ujoint.type == urdf::Joint::PLANAR ? "planar"
                                                               : "unknown";
      fail(source, where + ": type '" + type +
                       "' is not supported (use fixed, revolute, continuous or prismatic)");
    }
  }
}

// A joint from its parent link: type, axis and limits checked (dof and child_link set by the
// caller).
Joint makeJoint(const urdf::Joint& ujoint, int parent_link, const std::string& source) {
  Joint joint;
  joint.name = ujoint.name;
  joint.parent_link = parent_link;
  joint.X_PJ = toIso3(ujoint.parent_to_joint_origin_transform);
  const std::string where = "joint '" + joint.name + "'";
  joint.type = jointType(ujoint, source, where);
  if (joint.type == JointType::kFixed) return joint;
  const Vec3 axis(ujoint.axis.x, ujoint.axis.y, ujoint.axis.z);
  if (!axis.allFinite() || axis.norm() < 1e-12) fail(source, where + ": zero axis");
  joint.axis_J = axis.normalized();
  if (ujoint.type == urdf::Joint::CONTINUOUS) {
    joint.lower = -std::numeric_limits<double>::infinity();
    joint.upper = std::numeric_limits<double>::infinity();
    return joint;
  }
  if (!ujoint.limits) fail(source, where + ": <limit> is required");
  joint.lower = ujoint.limits->lower;
  joint.upper = ujoint.limits->upper;
  if (!std::isfinite(joint.lower) || !std::isfinite(joint.upper) || joint.lower > joint.upper) {
    fail(source, where + ": limits [" + num(joint.lower) + ", " + num(joint.upper) +
                     "] are not an interval");
  }
  return joint;
}

// Movable joints on the tree path between two links; fixed joints weld links together.
int movableJointsBetween(const std::vector<Link>& links, const std::vector<Joint>& joints, int a,
                         int b) {
  std::map<int, int> up_from_a;  // ancestor link -> movable joints from a
  for (int l = a, n = 0;;) {
    up_from_a[l] = n;
    const int j = links[l].parent_joint;
    if (j < 0) break;
    n += joints[j].type == JointType::kFixed ? 0 : 1;
    l = joints[j].parent_link;
  }
  int n = 0;
  for (int l = b;;) {
    if (auto it = up_from_a.find(l); it != up_from_a.end()) return n + it->second;
    const int j = links[l].parent_joint;
    n += joints[j].type == JointType::kFixed ? 0 : 1;
    l = joints[j].parent_link;
  }
}

}  // namespace

RobotModel RobotModel::loadUrdf(const fs::path& urdf_in, const std::optional<fs::path>& srdf,
                                const std::optional<fs::path>& package_root) {
  std::error_code ec;
  const fs::path urdf = fs::absolute(urdf_in, ec).lexically_normal();
  const std::string source = urdf.string();
  const std::string text = robot::readText(urdf, "URDF");

  // TinyXML first: it reports the row of a syntax error, and gives the joints' file order.
  TiXmlDocument doc;
  robot::parseXml(doc, text, urdf);
  UrdfPrescan scan = prescanUrdf(doc, source);
  const urdf::ModelInterfaceSharedPtr model = parseUrdfModel(text, source);
  const urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root) fail(source, "invalid URDF: no root link");

  RobotModel robot;
  robot.name_ = model->getName();
  robot.urdf_path_ = urdf;

  // Depth-first from the root so that parents precede children; siblings in file order.
  std::function<void(const urdf::LinkConstSharedPtr&, int)> visit;
  visit = [&](const urdf::LinkConstSharedPtr& ulink, int parent_joint) {
    const int index = static_cast<int>(robot.links_.size());
    if (parent_joint >= 0) robot.joints_[parent_joint].child_link = index;
    robot.links_.push_back(makeLink(*ulink, parent_joint, scan.has_collision, urdf, package_root));

    std::vector<urdf::JointSharedPtr> children = ulink->child_joints;
    std::stable_sort(children.begin(), children.end(), [&](const auto& a, const auto& b) {
      return scan.joint_file_order[a->name] < scan.joint_file_order[b->name];
    });
    for (const auto& ujoint : children) {
      Joint joint = makeJoint(*ujoint, index, source);
      if (joint.type != JointType::kFixed) {
        joint.dof = static_cast<int>(robot.dof_joints_.size());
        robot.dof_joints_.push_back(static_cast<int>(robot.joints_.size()));
      }
      robot.joints_.push_back(joint);
      const urdf::LinkConstSharedPtr child = model->getLink(ujoint->child_link_name);
      if (!child)
        fail(source, "joint '" + joint.name + "': unknown child link '" +
                         ujoint->child_link_name + "'");
      visit(child, static_cast<int>(robot.joints_.size()) - 1);
    }
  };
  visit(root, -1);

  for (int i = 0; i < static_cast<int>(robot.links_.size()); ++i) {
    if (robot.links_[i].obb_L) robot.collision_links_.push_back(i);
  }
  // The pair set I: the collision-link pairs the SRDF does not disable, or without an SRDF
  // those more than one movable joint apart.
  std::set<std::pair<int, int>> disabled;
  if (srdf) disabled = robot::readSrdfDisabledPairs(*srdf, robot, urdf);
  const auto& cl = robot.collision_links_;
  for (std::size_t i = 0; i < cl.size(); ++i) {
    for (std::size_t k = i + 1; k < cl.size(); ++k) {
      const std::pair<int, int> pair{cl[i], cl[k]};
      const bool excluded =
          srdf ? disabled.count(pair) > 0
               : movableJointsBetween(robot.links_, robot.joints_, pair.first, pair.second) <= 1;
      if (!excluded) robot.self_pairs_.push_back(pair);
    }
  }
  return robot;
}

int RobotModel::linkIndex(const std::string& name) const {
  for (std::size_t i = 0; i < links_.size(); ++i) {
    if (links_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

int RobotModel::jointIndex(const std::string& name) const {
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    if (joints_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

void RobotModel::setSelfCollisionPairs(std::vector<std::pair<int, int>> pairs) {
  const std::string source = "robot '" + name_ + "'";
  const int n = static_cast<int>(links_.size());
  for (auto& [a, b] : pairs) {
    const std::string what =
        "self-collision pair (" + std::to_string(a) + ", " + std::to_string(b) + ")";
    if (a < 0 || b < 0 || a >= n || b >= n) fail(source, what + ": no such link");
    if (a == b) fail(source, what + ": link '" + links_[a].name + "' paired with itself");
    for (int l : {a, b}) {
      if (!links_[l].obb_L) {
        fail(source, what + ": link '" + links_[l].name + "' has no collision geometry");
      }
    }
    if (a > b) std::swap(a, b);
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  self_pairs_ = std::move(pairs);
}

void RobotModel::checkConfiguration(std::vector<double>& q, const std::string& source, int row,
                                    bool clamp) const {
  if (static_cast<int>(q.size()) != numDof()) {
    fail(source, row,
         "configuration has " + std::to_string(q.size()) + " values but robot '" + name_ +
             "' has " + std::to_string(numDof()) + " joints");
  }
  for (int i = 0; i < numDof(); ++i) {
    const Joint& joint = joints_[dof_joints_[i]];
    double& v = q[i];
    if (!std::isfinite(v)) fail(source, row, "joint " + joint.name + " = " + num(v) + " is not finite");
    if (v >= joint.lower && v <= joint.upper) continue;
    if (clamp || (v >= joint.lower - kLimitTolerance && v <= joint.upper + kLimitTolerance)) {
      v = std::clamp(v, joint.lower, joint.upper);
      continue;
    }
    const char* unit = joint.type == JointType::kPrismatic ? " m" : " rad";
    fail(source, row,
         "joint " + joint.name + " = " + num(v) + unit + " is outside [" + num(joint.lower) + ", " +
             num(joint.upper) + "]");
  }
}

}  // namespace manipcd
