#include "manipcd/bullet/CollisionShapes/btLinkPolyhedronShape.h"

#include "bullet/convert.h"
#include "manipcd/core/error.h"

namespace manipcd {

btLinkPolyhedronShape::btLinkPolyhedronShape(const Obb& box_L, int link_index)
    : m_polyhedron_L(Polyhedron::fromObb(box_L)), m_obb_L(box_L), m_linkIndex(link_index) {
  build();
}

btLinkPolyhedronShape::btLinkPolyhedronShape(const Polyhedron& P_L, int link_index)
    : m_polyhedron_L(P_L), m_linkIndex(link_index) {
  build();
}

void btLinkPolyhedronShape::build() {
  if (m_polyhedron_L.vertices.empty()) {
    if (m_obb_L) {
      for (const Vec3& c : m_obb_L->corners()) m_polyhedron_L.vertices.push_back(c);
    } else {
      fail("btLinkPolyhedronShape", "link " + std::to_string(m_linkIndex) +
                                        ": polyhedron has no vertices (build it from a hull)");
    }
  }
  m_shapeType = kLinkPolyhedronShapeType;
  // The original vertices, unmodified; margin 0 so GJK sees exactly this solid.
  for (const Vec3& v : m_polyhedron_L.vertices) addPoint(detail::toBt(v), false);
  setMargin(0);
  recalcLocalAabb();
}

}  // namespace manipcd
