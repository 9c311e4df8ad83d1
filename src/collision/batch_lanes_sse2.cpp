// The batch kernel for 2 lanes of double (compiled with the ISA's flags: src/collision/CMakeLists.txt).
#define MANIPCD_LANE_TYPE D2
#define MANIPCD_LANE_ENTRY runLanes2
#include "collision/batch_lanes_impl.h"
