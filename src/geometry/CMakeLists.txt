# OBBs, half-space polyhedra, convex hulls (Qhull), method 1's LP, and surface meshes read from
# files (mesh_loader.cpp through the mesh reader helper below).
manipcd_add_stage(geometry HEADERS geometry PRIVATE_DIR src/geometry)
target_sources(manipcd_geometry PRIVATE obb.cpp polyhedron.cpp lp_intersection.cpp
               polygon_mesh.cpp mesh_loader.cpp mesh_reader/client.cpp)
target_link_libraries(manipcd_geometry PUBLIC manipcd_core PRIVATE Qhull::qhull_r)

# manipcd-mesh-reader: the only program that links assimp. The library starts it for every mesh
# file (mesh_reader/client.cpp), so that no file can crash, hang or exhaust the caller (issue 16).
# It belongs to this stage (loadMeshFile is here) and is found at run time: beside the program or
# in its ../libexec/manipcd/, else through the installed package (manipcdConfig.cmake), else here.
include(GNUInstallDirs)
# The assimp side is an object library so that tests/scene/bench_mesh_reader can time it in-process.
add_library(manipcd_assimp_reader OBJECT mesh_reader/assimp_reader.cpp)
target_include_directories(manipcd_assimp_reader PUBLIC ${MANIPCD_LAYER_DIR}/src/geometry)
target_link_libraries(manipcd_assimp_reader PUBLIC assimp::assimp PRIVATE manipcd_warnings)
add_executable(manipcd_mesh_reader mesh_reader/main.cpp mesh_reader/cloud_reader.cpp)
set_target_properties(manipcd_mesh_reader PROPERTIES OUTPUT_NAME manipcd-mesh-reader)
target_link_libraries(manipcd_mesh_reader PRIVATE manipcd_assimp_reader manipcd_warnings)
# Whatever links the library gets the helper built too.
add_dependencies(manipcd_geometry manipcd_mesh_reader)
set_property(SOURCE mesh_reader/client.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  "MANIPCD_MESH_READER_BUILD_PATH=\"$<TARGET_FILE:manipcd_mesh_reader>\""
  "MANIPCD_MESH_READER_INSTALL_PATH=\"${CMAKE_INSTALL_FULL_LIBEXECDIR}/manipcd/manipcd-mesh-reader\"")
