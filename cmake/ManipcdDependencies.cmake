# Third-party packages, all from Debian 12. Each is wrapped or used through an imported target.

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(Qhull REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(assimp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# Bullet: the float64 config. A plain find_package(Bullet) silently takes CMake's FindBullet
# module and the float libraries; BT_USE_DOUBLE_PRECISION must then not be defined. The config
# exports relative paths and no targets, so we wrap it in one INTERFACE target with the define.
find_package(Bullet REQUIRED CONFIG CONFIGS BulletConfig-float64.cmake)
if(NOT BULLET_DEFINITIONS MATCHES "BT_USE_DOUBLE_PRECISION")
  message(FATAL_ERROR "Bullet config at ${Bullet_DIR} is not the float64 build")
endif()
add_library(manipcd_bullet INTERFACE)
add_library(manipcd::bullet ALIAS manipcd_bullet)
target_compile_definitions(manipcd_bullet INTERFACE BT_USE_DOUBLE_PRECISION)
foreach(dir ${BULLET_INCLUDE_DIRS})
  target_include_directories(manipcd_bullet SYSTEM INTERFACE ${BULLET_ROOT_DIR}/${dir})
endforeach()
foreach(lib BulletDynamics-float64 BulletCollision-float64 LinearMath-float64)
  find_library(MANIPCD_${lib}_PATH ${lib} HINTS ${BULLET_ROOT_DIR}/${BULLET_LIBRARY_DIRS} REQUIRED)
  target_link_libraries(manipcd_bullet INTERFACE ${MANIPCD_${lib}_PATH})
endforeach()
