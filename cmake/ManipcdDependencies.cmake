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

# Off-screen rendering (render/): libpng always; OSMesa optional, so that the library and the CLI
# build without it (`manipcd run` then gives verdicts only, and GL tests skip).
find_package(PNG REQUIRED)
set(MANIPCD_WITH_OSMESA AUTO CACHE STRING
    "Off-screen rendering through OSMesa: AUTO (when pkg-config finds osmesa), ON, OFF")
set_property(CACHE MANIPCD_WITH_OSMESA PROPERTY STRINGS AUTO ON OFF)
set(MANIPCD_HAVE_OSMESA OFF)
if(NOT MANIPCD_WITH_OSMESA STREQUAL "OFF")
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(OSMesa QUIET IMPORTED_TARGET osmesa)
  endif()
  if(OSMesa_FOUND)
    set(MANIPCD_HAVE_OSMESA ON)
    message(STATUS "OSMesa ${OSMesa_VERSION}: off-screen rendering on")
  elseif(MANIPCD_WITH_OSMESA STREQUAL "ON")
    message(FATAL_ERROR "MANIPCD_WITH_OSMESA=ON but pkg-config finds no osmesa "
                        "(Debian: apt install libosmesa6-dev)")
  else()
    message(STATUS "OSMesa not found: building without off-screen rendering")
  endif()
endif()

# FCL 0.7 (optional, Debian libfcl-dev): `manipcd bench` uses it as a baseline and the narrow
# phase tests as an independent reference; without it
# the bench reports its rows as "FCL not built".
set(MANIPCD_WITH_FCL AUTO CACHE STRING "FCL baselines in manipcd bench: AUTO, ON, OFF")
set_property(CACHE MANIPCD_WITH_FCL PROPERTY STRINGS AUTO ON OFF)
set(MANIPCD_HAVE_FCL OFF)
if(NOT MANIPCD_WITH_FCL STREQUAL "OFF")
  find_package(fcl 0.7 QUIET)
  if(fcl_FOUND AND TARGET fcl)
    set(MANIPCD_HAVE_FCL ON)
    message(STATUS "FCL ${fcl_VERSION}: bench baselines on")
  elseif(MANIPCD_WITH_FCL STREQUAL "ON")
    message(FATAL_ERROR "MANIPCD_WITH_FCL=ON but FCL 0.7 is not found (Debian: apt install libfcl-dev)")
  else()
    message(STATUS "FCL not found: manipcd bench without FCL baselines")
  endif()
endif()

# OMPL 1.5 (Debian libompl-dev, required): the planner adapters in src/ompl and `manipcd plan`.
# Its config (/usr/share/ompl/cmake) sets variables only, no target; it lists /usr/include among
# its include directories (a system directory ahead of the compiler's own breaks #include_next)
# and, in OMPL_LIBRARIES, Boost's unversioned .so links, which only libboost-*-dev packages that
# libompl-dev does not pull in provide. libompl.so names its Boost libraries itself, so we wrap
# just libompl and OMPL's own header directory in one target.
find_package(ompl 1.5 REQUIRED CONFIG)
find_library(MANIPCD_OMPL_LIBRARY NAMES ompl HINTS ${OMPL_LIBRARY_DIR} REQUIRED)
add_library(manipcd_ompl_thirdparty INTERFACE)
target_include_directories(manipcd_ompl_thirdparty SYSTEM INTERFACE ${OMPL_INCLUDE_DIR})
target_link_libraries(manipcd_ompl_thirdparty INTERFACE ${MANIPCD_OMPL_LIBRARY})
