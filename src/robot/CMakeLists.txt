target_sources(manipcd PRIVATE robot_model.cpp kinematics.cpp)
