# The Bullet extension, a library of its own on top of manipcd: the core library and the CUDA path
# stay free of Bullet headers, and only users who link manipcd::bullet_ext see Bullet (its public
# headers include Bullet's, so Bullet and BT_USE_DOUBLE_PRECISION travel with it, PUBLIC).
add_library(manipcd_bullet_ext
  CollisionShapes/btLinkPolyhedronShape.cpp
  CollisionShapes/btSampledObstacleShape.cpp
  CollisionDispatch/algorithm_results.cpp
  CollisionDispatch/btLinkObstacleCollisionAlgorithm.cpp
  CollisionDispatch/btLinkPairCollisionAlgorithm.cpp
  CollisionDispatch/btManipcdCollisionConfiguration.cpp
  CollisionDispatch/btManipulatorWorld.cpp
  Dynamics/btManipulatorDynamicsWorld.cpp
  CollisionDispatch/btGpuCollisionDispatcher.cpp
  NarrowPhaseCollision/GjkReference.cpp)
add_library(manipcd::bullet_ext ALIAS manipcd_bullet_ext)
target_include_directories(manipcd_bullet_ext PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(manipcd_bullet_ext PUBLIC manipcd manipcd::bullet PRIVATE manipcd_warnings)
