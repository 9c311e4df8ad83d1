# The Bullet extension, the bullet_ext stage (manipcd::bullet_ext) on top of gpu: the core stages
# stay free of Bullet headers, and only users who link manipcd::bullet_ext see Bullet (its public
# headers include Bullet's, so Bullet and BT_USE_DOUBLE_PRECISION travel with it, PUBLIC). It uses
# collision's private kernels through manipcd_collision_internal.
manipcd_add_stage(bullet_ext HEADERS bullet PRIVATE_DIR src/bullet)
target_sources(manipcd_bullet_ext PRIVATE
  CollisionShapes/btLinkPolyhedronShape.cpp
  CollisionShapes/btSampledObstacleShape.cpp
  CollisionDispatch/algorithm_results.cpp
  CollisionDispatch/btLinkObstacleCollisionAlgorithm.cpp
  CollisionDispatch/btLinkPairCollisionAlgorithm.cpp
  CollisionDispatch/btManipcdCollisionConfiguration.cpp
  CollisionDispatch/ManipulatorWorld.cpp
  CollisionDispatch/obstacle_algorithms.cpp
  Dynamics/ManipulatorDynamicsWorld.cpp
  Dynamics/mass_properties.cpp
  CollisionDispatch/btGpuCollisionDispatcher.cpp
  NarrowPhaseCollision/GjkReference.cpp)
target_link_libraries(manipcd_bullet_ext PUBLIC manipcd_gpu manipcd::bullet
                      PRIVATE $<BUILD_INTERFACE:manipcd_collision_internal>)
