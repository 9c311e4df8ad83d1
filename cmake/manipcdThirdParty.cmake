# The wrapper targets of the two system packages that export no usable targets, shared by the
# build (cmake/ManipcdDependencies.cmake) and the installed package (manipcdConfig.cmake), so that
# the installed export names them and each user's configure finds the libraries again: no
# absolute path of the build machine is written into the package.
#   manipcd_thirdparty_bullet(): manipcd::bullet, Bullet's float64 libraries with
#     BT_USE_DOUBLE_PRECISION. A plain find_package(Bullet) silently takes CMake's FindBullet
#     module and the float libraries; BT_USE_DOUBLE_PRECISION must then not be defined. The
#     config exports relative paths and no targets.
#   manipcd_thirdparty_ompl(): manipcd::ompl_thirdparty, libompl and OMPL's own header directory.
#     OMPL's config (/usr/share/ompl/cmake) sets variables only; it lists /usr/include among its
#     include directories (a system directory ahead of the compiler's own breaks #include_next)
#     and, in OMPL_LIBRARIES, Boost's unversioned .so links, which only libboost-*-dev packages
#     that libompl-dev does not pull in provide. libompl.so names its Boost libraries itself.
# Each sets manipcd_thirdparty_<name>_FOUND and, when not found, manipcd_thirdparty_message.

macro(manipcd_thirdparty_bullet)
  set(manipcd_thirdparty_bullet_FOUND FALSE)
  if(TARGET manipcd::bullet)
    set(manipcd_thirdparty_bullet_FOUND TRUE)
  else()
    find_package(Bullet QUIET CONFIG CONFIGS BulletConfig-float64.cmake)
    if(NOT Bullet_FOUND)
      set(manipcd_thirdparty_message "Bullet's float64 config (BulletConfig-float64.cmake) not found "
                                     "(Debian: apt install libbullet-dev)")
    elseif(NOT BULLET_DEFINITIONS MATCHES "BT_USE_DOUBLE_PRECISION")
      set(manipcd_thirdparty_message "Bullet config at ${Bullet_DIR} is not the float64 build")
    else()
      set(_manipcd_bullet_libs)
      set(_manipcd_bullet_ok TRUE)
      foreach(_manipcd_lib BulletDynamics-float64 BulletCollision-float64 LinearMath-float64)
        find_library(MANIPCD_${_manipcd_lib}_PATH ${_manipcd_lib}
                     HINTS ${BULLET_ROOT_DIR}/${BULLET_LIBRARY_DIRS})
        if(MANIPCD_${_manipcd_lib}_PATH)
          list(APPEND _manipcd_bullet_libs ${MANIPCD_${_manipcd_lib}_PATH})
        else()
          set(_manipcd_bullet_ok FALSE)
          set(manipcd_thirdparty_message "Bullet library ${_manipcd_lib} not found")
        endif()
      endforeach()
      if(_manipcd_bullet_ok)
        add_library(manipcd::bullet INTERFACE IMPORTED)
        set(_manipcd_bullet_dirs)
        foreach(_manipcd_dir ${BULLET_INCLUDE_DIRS})
          list(APPEND _manipcd_bullet_dirs ${BULLET_ROOT_DIR}/${_manipcd_dir})
        endforeach()
        set_target_properties(manipcd::bullet PROPERTIES
          INTERFACE_COMPILE_DEFINITIONS BT_USE_DOUBLE_PRECISION
          INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${_manipcd_bullet_dirs}"
          INTERFACE_INCLUDE_DIRECTORIES "${_manipcd_bullet_dirs}"
          INTERFACE_LINK_LIBRARIES "${_manipcd_bullet_libs}")
        set(manipcd_thirdparty_bullet_FOUND TRUE)
      endif()
    endif()
  endif()
endmacro()

macro(manipcd_thirdparty_ompl)
  set(manipcd_thirdparty_ompl_FOUND FALSE)
  if(TARGET manipcd::ompl_thirdparty)
    set(manipcd_thirdparty_ompl_FOUND TRUE)
  else()
    find_package(ompl 1.5 QUIET CONFIG)
    if(ompl_FOUND)
      find_library(MANIPCD_OMPL_LIBRARY NAMES ompl HINTS ${OMPL_LIBRARY_DIR})
    endif()
    if(ompl_FOUND AND MANIPCD_OMPL_LIBRARY)
      add_library(manipcd::ompl_thirdparty INTERFACE IMPORTED)
      set_target_properties(manipcd::ompl_thirdparty PROPERTIES
        INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${OMPL_INCLUDE_DIR}"
        INTERFACE_INCLUDE_DIRECTORIES "${OMPL_INCLUDE_DIR}"
        INTERFACE_LINK_LIBRARIES "${MANIPCD_OMPL_LIBRARY}")
      set(manipcd_thirdparty_ompl_FOUND TRUE)
    else()
      set(manipcd_thirdparty_message "OMPL 1.5 not found (Debian: apt install libompl-dev)")
    endif()
  endif()
endmacro()
