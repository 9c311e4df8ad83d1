target_sources(manipcd PRIVATE checker.cpp)
