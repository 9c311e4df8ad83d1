// Deprecated header path (issue 14): the class is manipcd::ManipulatorDynamicsWorld, declared in
// ManipulatorDynamicsWorld.h. This header and the alias manipcd::btManipulatorDynamicsWorld are
// kept for one release, then removed.
#pragma once

#include "manipcd/bullet/Dynamics/ManipulatorDynamicsWorld.h"
