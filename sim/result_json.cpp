#include "sim/result_json.h"

namespace manipcd::sim {

nlohmann::json vec3Json(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json pairsJson(const RobotModel& robot, const Scene& scene,
                         const std::vector<PairHit>& pairs) {
  nlohmann::json out = nlohmann::json::array();
  for (const PairHit& p : pairs) {
    nlohmann::json jp = {{"link", robot.links()[p.link].name}};
    if (p.obstacle >= 0)
      jp["obstacle"] = scene.obstacles[p.obstacle].name;
    else
      jp["other_link"] = robot.links()[p.other_link].name;
    out.push_back(jp);
  }
  return out;
}

nlohmann::json contactsJson(const RobotModel& robot, const Scene& scene,
                            const std::vector<Contact>& contacts) {
  nlohmann::json out = nlohmann::json::array();
  for (const Contact& c : contacts) {
    nlohmann::json jc = {{"link", robot.links()[c.link].name},
                         {"point", vec3Json(c.p_W)},
                         {"normal", vec3Json(c.normal_W)},
                         {"depth", c.depth}};
    if (c.obstacle >= 0) {
      jc["obstacle"] = scene.obstacles[c.obstacle].name;
      jc["sample"] = c.point;
    } else {
      jc["other_link"] = robot.links()[c.other_link].name;
    }
    out.push_back(jc);
  }
  return out;
}

}  // namespace manipcd::sim
