// The mass properties ManipulatorDynamicsWorld gives a dynamic obstacle, from its closed surface.
#pragma once

#include "manipcd/core/types.h"
#include "manipcd/geometry/mesh.h"

namespace manipcd::detail {

/// Volume (m³), centre of mass and inertia at unit density (about the centre, axes of the
/// surface's frame) of the solid a closed surface bounds.
struct MassProperties {
  double volume = 0.0;
  Vec3 c_W = Vec3::Zero();
  Mat3 inertia_W = Mat3::Zero();
};

/// Faces counter-clockwise seen from outside; signed tetrahedra from the origin. A surface that
/// encloses no volume (open, flat, or inside out) gives volume <= 0 and c_W, inertia_W zero.
MassProperties solidMassProperties(const PolygonMesh& surface_W);

/// The principal frame of a solid with these properties: origin at the centre of mass, axes the
/// inertia's eigenvectors (right-handed), and the principal moments for `mass` (kg) spread
/// uniformly over the volume. `mp.volume` must be positive.
struct PrincipalFrame {
  Iso3 X_WO = Iso3::Identity();
  Vec3 inertia_O = Vec3::Zero();  ///< kg·m², about the axes of O
};
PrincipalFrame principalFrame(const MassProperties& mp, double mass);

}  // namespace manipcd::detail
