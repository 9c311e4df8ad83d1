// A check's verdict as JSON records, the same in `manipcd check --json` and the replay's
// contacts.jsonl, so that both name pairs and contacts alike.
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "manipcd/collision/checker.h"

namespace manipcd::sim {

nlohmann::json vec3Json(const Vec3& v);

/// One record per colliding pair: link, and obstacle or other_link, by name.
nlohmann::json pairsJson(const RobotModel& robot, const Scene& scene,
                         const std::vector<PairHit>& pairs);

/// One record per contact: link, point, normal, depth, and obstacle + sample or other_link.
nlohmann::json contactsJson(const RobotModel& robot, const Scene& scene,
                            const std::vector<Contact>& contacts);

}  // namespace manipcd::sim
