// Deprecated header path (issue 14): the class is manipcd::ManipulatorWorld, declared in
// ManipulatorWorld.h. This header and the alias manipcd::btManipulatorWorld are kept for one
// release, then removed.
#pragma once

#include "manipcd/bullet/CollisionDispatch/ManipulatorWorld.h"
