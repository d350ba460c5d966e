# The C replay, built as a project of your own builds it: only the installed package is used.
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<the prefix the package was installed into>
cmake_minimum_required(VERSION 3.16)
project(space_arm_replay LANGUAGES C)

find_package(space_arm_controller 0.1 REQUIRED)

add_executable(replay replay.c)
set_target_properties(replay PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_link_libraries(replay PRIVATE space_arm_controller::space_arm_controller)
