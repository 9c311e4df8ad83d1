#include "robot/srdf.h"

#include <algorithm>
#include <string>
#include <system_error>

#include "manipcd/core/error.h"
#include "robot/xml_input.h"

namespace manipcd::robot {
namespace fs = std::filesystem;

std::set<std::pair<int, int>> readSrdfDisabledPairs(const fs::path& srdf, const RobotModel& robot,
                                                    const fs::path& urdf) {
  std::error_code ec;
  const fs::path srdf_path = fs::absolute(srdf, ec).lexically_normal();
  const std::string srdf_source = srdf_path.string();
  TiXmlDocument srdf_doc;
  parseXml(srdf_doc, readText(srdf_path, "SRDF"), srdf_path);
  const TiXmlElement* srdf_root = srdf_doc.RootElement();
  if (srdf_root->ValueStr() != "robot") {
    fail(srdf_source, srdf_root->Row(), "root element must be <robot>");
  }
  std::set<std::pair<int, int>> disabled;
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
             std::string("unknown link '") + name + "' (robot '" + robot.name() + "' in " +
                 urdf.filename().string() + ")");
      }
    }
    disabled.emplace(std::min(l1, l2), std::max(l1, l2));
  }
  return disabled;
}

}  // namespace manipcd::robot
