# The controller's C ABI as a CMake and pkg-config package. From the repository root:
#
#   cmake -S controller/c-api -B target/c-api
#   cmake --build target/c-api
#   cmake --install target/c-api --prefix "$HOME/.local"
#
# installs include/ (the C header, the contract's header and the C++ wrapper), lib/ (the shared
# and the static library, without debug info), lib/cmake/space_arm_controller/ (the package for
# find_package) and lib/pkgconfig/space_arm_controller.pc. Cargo builds the library; this file
# only drives it and lays out what it built.
cmake_minimum_required(VERSION 3.16)

# The version is the workspace's, so the package and the crate cannot disagree.
set(workspace "${CMAKE_CURRENT_SOURCE_DIR}/../..")
file(STRINGS "${workspace}/Cargo.toml" version_line REGEX "^version = \"[0-9]+\\.[0-9]+\\.[0-9]+\"$" LIMIT_COUNT 1)
string(REGEX MATCH "[0-9]+\\.[0-9]+\\.[0-9]+" workspace_version "${version_line}")
if(NOT workspace_version)
  message(FATAL_ERROR "no `version = \"X.Y.Z\"` line in ${workspace}/Cargo.toml")
endif()
project(space_arm_controller VERSION ${workspace_version} LANGUAGES C)

find_program(CARGO cargo HINTS "$ENV{CARGO_HOME}/bin" "$ENV{HOME}/.cargo/bin")
if(NOT CARGO)
  message(FATAL_ERROR "cargo not found: install the Rust toolchain (https://rustup.rs) or pass -DCARGO=/path/to/cargo")
endif()

# Cargo's own target folder inside the build folder: the build writes nothing into the sources.
set(cargo_target "${CMAKE_CURRENT_BINARY_DIR}/cargo")
set(built "${cargo_target}/c-dist")
set(staged "${CMAKE_CURRENT_BINARY_DIR}/lib")
set(static_library "${staged}/libspace_arm_controller.a")
set(shared_library "${staged}/libspace_arm_controller.so")

# Runs every build (cargo knows what changed). The c-dist profile is release without line tables;
# the static library also holds the Rust standard library's objects, whose debug info is stripped.
add_custom_target(space_arm_controller_library ALL
  COMMAND "${CARGO}" build --locked --profile c-dist -p space-arm-controller-c --lib --target-dir "${cargo_target}"
  COMMAND "${CMAKE_COMMAND}" -E make_directory "${staged}"
  COMMAND "${CMAKE_COMMAND}" -E copy "${built}/libspace_arm_controller.a" "${built}/libspace_arm_controller.so" "${staged}"
  COMMAND "${CMAKE_STRIP}" --strip-debug "${static_library}"
  WORKING_DIRECTORY "${workspace}"
  BYPRODUCTS "${static_library}" "${shared_library}"
  COMMENT "cargo build --profile c-dist -p space-arm-controller-c"
  USES_TERMINAL)

include(CMakePackageConfigHelpers)
# 0.x: a minor version may change the ABI (space_arm_controller_abi_version() says which).
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/space_arm_controllerConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
configure_file(cmake/space_arm_controller.pc.in "${CMAKE_CURRENT_BINARY_DIR}/space_arm_controller.pc" @ONLY)

install(FILES
  include/space_arm_controller.h
  include/space_arm_controller.hpp
  "${workspace}/ipc-types/include/space_arm_ipc.h"
  DESTINATION include)
install(FILES "${static_library}" DESTINATION lib)
install(PROGRAMS "${shared_library}" DESTINATION lib)
install(FILES
  cmake/space_arm_controllerConfig.cmake
  "${CMAKE_CURRENT_BINARY_DIR}/space_arm_controllerConfigVersion.cmake"
  DESTINATION lib/cmake/space_arm_controller)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/space_arm_controller.pc" DESTINATION lib/pkgconfig)
