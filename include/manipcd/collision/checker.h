// The facade: one configuration in, a verdict and contacts out, whichever method runs underneath.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "manipcd/core/types.h"
#include "manipcd/robot/robot_model.h"
#include "manipcd/scene/scene.h"

namespace manipcd {

enum class Method {
  kLp,          ///< method 1: polyhedron vs polyhedron feasibility (Farkas), obstacles as polyhedra
  kPoints,      ///< method 2, IV-B: obstacle sample points vs link OBBs (the paper's choice)
  kLinkPoints,  ///< method 2, IV-A: link mesh points vs obstacle polyhedra (misses obstacles
                ///< wholly inside a link: the paper's documented blind spot)
};

const char* methodName(Method m);
/// Parses "lp", "points", "link-points"; throws Error otherwise.
Method parseMethod(const std::string& name);

enum class ContactMode {
  kNone,     ///< verdict only: stops at the first colliding pair, no contacts
  kPerPair,  ///< every pair examined; for each colliding pair its deepest contact
  kAll,      ///< every contact of every pair (up to Request::max_contacts)
};

struct Request {
  Method method = Method::kPoints;
  /// Links are grown by this distance (metres) before testing: a safety margin.
  double margin = 0.0;
  bool self_collision = true;
  ContactMode contacts = ContactMode::kNone;
  std::size_t max_contacts = 1u << 20;  ///< cap for kAll
};

/// One contact, in Bullet's convention (manifold body A = link, body B = obstacle): the point lies
/// on the obstacle, the unit normal points from the obstacle toward the link, depth < 0 means
/// penetration, and the point on the link is p_W + normal_W * depth.
///  - kPoints: p_W is the sample inside the link, -depth its smallest slack to the link's faces,
///    normal_W = -(outward normal of that face).
///  - kLinkPoints: the link surface point lies inside the obstacle; p_W is its projection on the
///    nearest obstacle face, normal_W that face's outward normal.
///  - kLp and self-collision: p_W is the LP witness, depth = t* (minus the radius of the largest
///    ball inside both solids), normal_W is zero (the LP gives no direction).
struct Contact {
  int link = -1;      ///< link index in RobotModel::links
  int obstacle = -1;  ///< obstacle index; -1 for a self-collision contact
  int other_link = -1;  ///< for self-collision
  std::int64_t point = -1;  ///< sample index within the obstacle (or link mesh point for IV-A)
  Vec3 p_W = Vec3::Zero();
  Vec3 normal_W = Vec3::Zero();
  double depth = 0.0;
};

struct PairHit {
  int link = -1;
  int obstacle = -1;    ///< -1 for self-collision
  int other_link = -1;  ///< >= 0 for self-collision
};

struct Result {
  bool colliding = false;
  /// Colliding pairs: only the first one with ContactMode::kNone, all of them otherwise.
  std::vector<PairHit> pairs;
  std::vector<Contact> contacts;
  std::uint64_t tests = 0;  ///< point or LP tests performed (for benchmarks)
};

/// Checks configurations of one robot against one static scene. Construction precomputes
/// everything static (points, polyhedra, link surface points); check() is const and thread-safe.
class Checker {
 public:
  Checker(const RobotModel& robot, const Scene& scene);
  ~Checker();
  Checker(Checker&&) noexcept;
  Checker& operator=(Checker&&) noexcept;

  /// q must already be validated (RobotModel::checkConfiguration).
  Result check(std::span<const double> q, const Request& request = {}) const;

  const RobotModel& robot() const;
  const Scene& scene() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace manipcd
