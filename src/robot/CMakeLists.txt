# Robot models (URDF/SRDF via urdfdom), kinematics, trajectory CSVs.
manipcd_add_stage(robot HEADERS robot PRIVATE_DIR src/robot)
target_sources(manipcd_robot PRIVATE robot_model.cpp xml_input.cpp srdf.cpp kinematics.cpp
               trajectory.cpp random_configurations.cpp)
target_link_libraries(manipcd_robot PUBLIC manipcd_geometry PRIVATE urdfdom::urdfdom_model)
