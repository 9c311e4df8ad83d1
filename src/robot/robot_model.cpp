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

std::string readText(const fs::path& file, const char* what) {
  std::error_code ec;
  if (!fs::exists(file, ec)) fail(file.string(), std::string(what) + " file not found");
  if (!fs::is_regular_file(file, ec)) fail(file.string(), std::string(what) + " is not a file");
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(file.string(), std::string("cannot open ") + what + " file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// TinyXML (and urdfdom after it) parses and frees elements recursively, one stack frame per level
/// of nesting: a file of nothing but nested elements (200,000 levels in 1.4 MB) overflowed the
/// stack and crashed the process. Real URDF and SRDF files nest a handful of levels, so deeper
/// files are refused before TinyXML sees them. The scan skips what cannot nest (comments, CDATA,
/// processing instructions, declarations, quoted attribute values); where it is unsure it counts a
/// level too many, never one too few.
void checkXmlDepth(const std::string& text, const fs::path& file) {
  constexpr int kMaxDepth = 256;
  const auto skipPast = [&](std::size_t from, const char* end) {
    const std::size_t at = text.find(end, from);
    return at == std::string::npos ? text.size() : at + std::strlen(end);
  };
  int depth = 0;
  for (std::size_t i = text.find('<'); i < text.size(); i = text.find('<', i)) {
    if (text.compare(i, 4, "<!--") == 0) {
      i = skipPast(i + 4, "-->");
    } else if (text.compare(i, 9, "<![CDATA[") == 0) {
      i = skipPast(i + 9, "]]>");
    } else if (text.compare(i, 2, "<?") == 0) {
      i = skipPast(i + 2, "?>");
    } else if (text.compare(i, 2, "<!") == 0) {
      i = skipPast(i + 2, ">");
    } else if (text.compare(i, 2, "</") == 0) {
      depth = std::max(0, depth - 1);
      i = skipPast(i + 2, ">");
    } else {
      const std::size_t start = i;
      char quote = 0;
      for (++i; i < text.size() && (quote != 0 || text[i] != '>'); ++i) {
        if (quote == 0 && (text[i] == '"' || text[i] == '\'')) {
          quote = text[i];
        } else if (text[i] == quote) {
          quote = 0;
        }
      }
      const bool self_closing = i < text.size() && text[i - 1] == '/';
      if (!self_closing && ++depth > kMaxDepth) {
        const int row = 1 + static_cast<int>(std::count(text.begin(), text.begin() + start, '\n'));
        fail(file.string(), row,
             "malformed XML: elements nested deeper than " + std::to_string(kMaxDepth) + " levels");
      }
    }
  }
}

/// TinyXML (UTF-8 mode) skips the continuation bytes a lead byte announces without looking at
/// them, so a multi-byte sequence cut short at the end of the text made it read past the buffer
/// (found by fuzz/fuzz_srdf, ASan). Text that is not well-formed UTF-8 is refused first.
void checkUtf8(const std::string& text, const fs::path& file) {
  for (std::size_t i = 0; i < text.size();) {
    const auto b = static_cast<unsigned char>(text[i]);
    const std::size_t n = b < 0x80 ? 1 : b >= 0xC2 && b <= 0xDF ? 2 : b >= 0xE0 && b <= 0xEF ? 3
                          : b >= 0xF0 && b <= 0xF4                ? 4
                                                                  : 0;
    bool ok = n > 0 && i + n <= text.size();
    for (std::size_t k = 1; ok && k < n; ++k)
      ok = (static_cast<unsigned char>(text[i + k]) & 0xC0) == 0x80;
    if (!ok) {
      const int row = 1 + static_cast<int>(std::count(text.begin(), text.begin() + i, '\n'));
      fail(file.string(), row, "malformed XML: not valid UTF-8");
    }
    i += n;
  }
}

/// Parses XML with line numbers; syntax errors are reported as "file:row: malformed XML: ...".
void parseXml(TiXmlDocument& doc, const std::string& text, const fs::path& file) {
  checkUtf8(text, file);
  checkXmlDepth(text, file);
  doc.Parse(text.c_str(), nullptr, TIXML_ENCODING_UTF8);
  if (doc.Error()) {
    fail(file.string(), doc.ErrorRow(), std::string("malformed XML: ") + doc.ErrorDesc());
  }
  if (doc.RootElement() == nullptr) fail(file.string(), "malformed XML: no root element");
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

}  // namespace

RobotModel RobotModel::loadUrdf(const fs::path& urdf_in, const std::optional<fs::path>& srdf,
                                const std::optional<fs::path>& package_root) {
  std::error_code ec;
  const fs::path urdf = fs::absolute(urdf_in, ec).lexically_normal();
  const std::string source = urdf.string();
  const std::string text = readText(urdf, "URDF");

  // TinyXML first: it reports the row of a syntax error, and gives the joints' file order.
  TiXmlDocument doc;
  parseXml(doc, text, urdf);
  std::map<std::string, int> joint_file_order;
  bool has_collision = false;
  // The joint graph must be a tree. urdfdom 3 accepts a joint whose parent is its own child (or
  // a longer cycle): the links past it silently vanish from the tree (a 6-joint arm loaded as a
  // 1-joint one), and the cycle of shared pointers it builds is leaked (found by
  // fuzz/fuzz_urdf). So cycles, and links with two parents, are refused here, before urdfdom
  // sees the file.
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
      joint_file_order.emplace(name, static_cast<int>(joint_file_order.size()));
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
      has_collision = true;
    }
  }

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

  urdf::ModelInterfaceSharedPtr model;
  {
    static std::mutex parse_mutex;
    const std::lock_guard<std::mutex> lock(parse_mutex);
    CapturedLog log;
    model = urdf::parseURDF(text);
    // urdfdom drops an element it cannot parse (e.g. <box size="nan 0.1 0.1"/>) with an error
    // message and still returns a model: the link would silently lose its collision geometry.
    if (!model || !log.firstError().empty()) {
      fail(source, "invalid URDF" + (log.firstError().empty() ? "" : ": " + log.firstError()));
    }
  }
  const urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root) fail(source, "invalid URDF: no root link");

  RobotModel robot;
  robot.name_ = model->getName();
  robot.urdf_path_ = urdf;

  // Depth-first from the root so that parents precede children; siblings in file order.
  std::function<void(const urdf::LinkConstSharedPtr&, int)> visit;
  visit = [&](const urdf::LinkConstSharedPtr& ulink, int parent_joint) {
    const int index = static_cast<int>(robot.links_.size());
    Link link;
    link.name = ulink->name;
    link.parent_joint = parent_joint;
    if (parent_joint >= 0) robot.joints_[parent_joint].child_link = index;

    // OBB from the <collision> elements; a URDF with no <collision> anywhere is visual-only and
    // gets its OBBs fitted to the visuals. (A link without <collision> in a URDF that has some
    // is deliberately geometry-free, like the RV-2F-Q's base: ROS's convention.)
    LinkGeometry geometry;
    if (has_collision) {
      for (const auto& c : ulink->collision_array) {
        if (c && c->geometry) {
          addGeometry(*c->geometry, toIso3(c->origin), link.name, urdf, package_root, geometry);
        }
      }
    }
    for (const auto& v : ulink->visual_array) {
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
    robot.links_.push_back(std::move(link));

    std::vector<urdf::JointSharedPtr> children = ulink->child_joints;
    std::stable_sort(children.begin(), children.end(), [&](const auto& a, const auto& b) {
      return joint_file_order[a->name] < joint_file_order[b->name];
    });
    for (const auto& ujoint : children) {
      Joint joint;
      joint.name = ujoint->name;
      joint.parent_link = index;
      joint.X_PJ = toIso3(ujoint->parent_to_joint_origin_transform);
      const std::string where = "joint '" + joint.name + "'";
      switch (ujoint->type) {
        case urdf::Joint::FIXED:
          joint.type = JointType::kFixed;
          break;
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS:
          joint.type = JointType::kRevolute;
          break;
        case urdf::Joint::PRISMATIC:
          joint.type = JointType::kPrismatic;
          break;
        default: {
          const char* type = ujoint->type == urdf::Joint::FLOATING ? "floating"
                             : ujoint->type == urdf::Joint::PLANAR ? "planar"
                                                                    : "unknown";
          fail(source, where + ": type '" + type +
                           "' is not supported (use fixed, revolute, continuous or prismatic)");
        }
      }
      if (joint.type != JointType::kFixed) {
        const Vec3 axis(ujoint->axis.x, ujoint->axis.y, ujoint->axis.z);
        if (!axis.allFinite() || axis.norm() < 1e-12) fail(source, where + ": zero axis");
        joint.axis_J = axis.normalized();
        if (ujoint->type == urdf::Joint::CONTINUOUS) {
          joint.lower = -std::numeric_limits<double>::infinity();
          joint.upper = std::numeric_limits<double>::infinity();
        } else {
          if (!ujoint->limits) fail(source, where + ": <limit> is required");
          joint.lower = ujoint->limits->lower;
          joint.upper = ujoint->limits->upper;
          if (!std::isfinite(joint.lower) || !std::isfinite(joint.upper) ||
              joint.lower > joint.upper) {
            fail(source, where + ": limits [" + num(joint.lower) + ", " + num(joint.upper) +
                             "] are not an interval");
          }
        }
        joint.dof = static_cast<int>(robot.dof_joints_.size());
        robot.dof_joints_.push_back(static_cast<int>(robot.joints_.size()));
      }
      robot.joints_.push_back(joint);
      const urdf::LinkConstSharedPtr child = model->getLink(ujoint->child_link_name);
      if (!child) fail(source, where + ": unknown child link '" + ujoint->child_link_name + "'");
      visit(child, static_cast<int>(robot.joints_.size()) - 1);
    }
  };
  visit(root, -1);

  for (int i = 0; i < static_cast<int>(robot.links_.size()); ++i) {
    if (robot.links_[i].obb_L) robot.collision_links_.push_back(i);
  }

  // Movable joints on the tree path between two links; fixed joints weld links together.
  auto movableJointsBetween = [&](int a, int b) {
    std::map<int, int> up_from_a;  // ancestor link -> movable joints from a
    for (int l = a, n = 0;;) {
      up_from_a[l] = n;
      const int j = robot.links_[l].parent_joint;
      if (j < 0) break;
      n += robot.joints_[j].type == JointType::kFixed ? 0 : 1;
      l = robot.joints_[j].parent_link;
    }
    int n = 0;
    for (int l = b;;) {
      if (auto it = up_from_a.find(l); it != up_from_a.end()) return n + it->second;
      const int j = robot.links_[l].parent_joint;
      n += robot.joints_[j].type == JointType::kFixed ? 0 : 1;
      l = robot.joints_[j].parent_link;
    }
  };

  std::set<std::pair<int, int>> disabled;
  if (srdf) {
    const fs::path srdf_path = fs::absolute(*srdf, ec).lexically_normal();
    const std::string srdf_source = srdf_path.string();
    TiXmlDocument srdf_doc;
    parseXml(srdf_doc, readText(srdf_path, "SRDF"), srdf_path);
    const TiXmlElement* srdf_root = srdf_doc.RootElement();
    if (srdf_root->ValueStr() != "robot") {
      fail(srdf_source, srdf_root->Row(), "root element must be <robot>");
    }
    for (const TiXmlElement* e = srdf_root->FirstChildElement("disable_collisions"); e != nullptr;
         e = e->NextSiblingElement("disable_collisions")) {
      const char* name1 = e->Attribute("link1");
      const char* name2 = e->Attribute("link2");
      if (name1 == nullptr || name2 == nullptr) {
        fail(srdf_source, e->Row(), "<disable_collisions> needs link1 and link2");
      }
      const int l1 = robot.linkIndex(name1), l2 = robot.linkIndex(name2);
      for (const auto& [index, name] : {std::pair{l1, name1}, std::pair{l2, name2}}) {
        if (index < 0) {
          fail(srdf_source, e->Row(),
               std::string("unknown link '") + name + "' (robot '" + robot.name_ + "' in " +
                   urdf.filename().string() + ")");
        }
      }
      disabled.emplace(std::min(l1, l2), std::max(l1, l2));
    }
  }
  const auto& cl = robot.collision_links_;
  for (std::size_t i = 0; i < cl.size(); ++i) {
    for (std::size_t k = i + 1; k < cl.size(); ++k) {
      const std::pair<int, int> pair{cl[i], cl[k]};
      const bool excluded = srdf ? disabled.count(pair) > 0
                                 : movableJointsBetween(pair.first, pair.second) <= 1;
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
