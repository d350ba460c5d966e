# The PTPPC/TD controller's C ABI, for find_package(space_arm_controller). Imported targets:
#
#   space_arm_controller::space_arm_controller         the shared library
#   space_arm_controller::space_arm_controller_static  the static library (with its system libraries)
#
# Both carry the include folder (space_arm_controller.h, space_arm_ipc.h, space_arm_controller.hpp).
# The paths are found from this file's place, so an installed tree can be moved.
get_filename_component(_space_arm_prefix "${CMAKE_CURRENT_LIST_DIR}/../../.." ABSOLUTE)

if(NOT TARGET space_arm_controller::space_arm_controller)
  add_library(space_arm_controller::space_arm_controller SHARED IMPORTED)
  set_target_properties(space_arm_controller::space_arm_controller PROPERTIES
    IMPORTED_LOCATION "${_space_arm_prefix}/lib/libspace_arm_controller.so"
    # Cargo gives the library no SONAME: link it by name (-lspace_arm_controller), not by path.
    IMPORTED_NO_SONAME TRUE
    INTERFACE_INCLUDE_DIRECTORIES "${_space_arm_prefix}/include")
endif()

if(NOT TARGET space_arm_controller::space_arm_controller_static)
  add_library(space_arm_controller::space_arm_controller_static STATIC IMPORTED)
  set_target_properties(space_arm_controller::space_arm_controller_static PROPERTIES
    IMPORTED_LOCATION "${_space_arm_prefix}/lib/libspace_arm_controller.a"
    IMPORTED_LINK_INTERFACE_LANGUAGES C
    # What the Rust standard library inside the archive needs from the system.
    INTERFACE_LINK_LIBRARIES "m;pthread;dl"
    INTERFACE_INCLUDE_DIRECTORIES "${_space_arm_prefix}/include")
endif()

unset(_space_arm_prefix)
