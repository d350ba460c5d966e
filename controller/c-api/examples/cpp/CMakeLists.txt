# The ros2_control-shaped C++ example, built as a project of your own builds it: only the
# installed package is used. It links the static library, as a plugin that ships alone would.
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<the prefix the package was installed into>
cmake_minimum_required(VERSION 3.16)
project(space_arm_ros2_style LANGUAGES CXX)

find_package(space_arm_controller 0.1 REQUIRED)

add_executable(ros2_style_controller ros2_style_controller.cpp)
set_target_properties(ros2_style_controller PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
target_link_libraries(ros2_style_controller PRIVATE space_arm_controller::space_arm_controller_static)
