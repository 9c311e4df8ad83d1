// The batch kernel for 8 lanes of double (compiled with the ISA's flags: src/collision/CMakeLists.txt).
#define MANIPCD_LANE_TYPE D8
#define MANIPCD_LANE_ENTRY runLanes8
#include "collision/batch_lanes_impl.h"
