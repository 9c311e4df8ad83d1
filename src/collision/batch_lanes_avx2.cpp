// The batch kernel for 4 lanes of double (compiled with the ISA's flags: src/collision/CMakeLists.txt).
#define MANIPCD_LANE_TYPE D4
#define MANIPCD_LANE_ENTRY runLanes4
#include "collision/batch_lanes_impl.h"
