# Third-party packages, all from Debian 12. Each is wrapped or used through an imported target.

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(Qhull REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(assimp REQUIRED)
find_package(Threads REQUIRED)
# The tool and the tests only; the library does not use them.
if(MANIPCD_BUILD_CLI)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(CLI11 REQUIRED)
endif()
include(manipcdThirdParty)

# Bullet (float64) for src/bullet and the tool: manipcd::bullet (cmake/manipcdThirdParty.cmake).
if(MANIPCD_WITH_BULLET)
  manipcd_thirdparty_bullet()
  if(NOT manipcd_thirdparty_bullet_FOUND)
    message(FATAL_ERROR "MANIPCD_WITH_BULLET: ${manipcd_thirdparty_message}")
  endif()
  add_library(manipcd_bullet INTERFACE)
  target_link_libraries(manipcd_bullet INTERFACE manipcd::bullet)
endif()

# Off-screen rendering (render/): libpng always; OSMesa optional, so that the library and the CLI
# build without it (`manipcd run` then gives verdicts only, and GL tests skip). Neither is looked
# for without the renderer.
if(MANIPCD_WITH_RENDER)
  find_package(PNG REQUIRED)
endif()
set(MANIPCD_WITH_OSMESA AUTO CACHE STRING
    "Off-screen rendering through OSMesa: AUTO (when pkg-config finds osmesa), ON, OFF")
set_property(CACHE MANIPCD_WITH_OSMESA PROPERTY STRINGS AUTO ON OFF)
set(MANIPCD_HAVE_OSMESA OFF)
if(MANIPCD_WITH_RENDER AND NOT MANIPCD_WITH_OSMESA STREQUAL "OFF")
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
if(MANIPCD_BUILD_CLI AND NOT MANIPCD_WITH_FCL STREQUAL "OFF")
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

# OMPL 1.5 (Debian libompl-dev) for src/ompl and `manipcd plan`: manipcd::ompl_thirdparty
# (cmake/manipcdThirdParty.cmake says why a wrapper).
if(MANIPCD_WITH_OMPL)
  manipcd_thirdparty_ompl()
  if(NOT manipcd_thirdparty_ompl_FOUND)
    message(FATAL_ERROR "MANIPCD_WITH_OMPL: ${manipcd_thirdparty_message}")
  endif()
endif()
