# The keyframe component alone: find_package(... COMPONENTS keyframe) and a
# program that links pcl_live_cluster::keyframe only (run_consumer_test.cmake
# checks that it loads no VTK library). C too: PCL's features component
# looks for VTK (an optional dependency of pcl_2d), whose VTK::mpi needs C.
cmake_minimum_required(VERSION 3.16)
project(plc_keyframe_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(pcl_live_cluster REQUIRED COMPONENTS keyframe)
add_executable(keyframe_consumer ${CMAKE_CURRENT_SOURCE_DIR}/../main.cpp)
target_link_libraries(keyframe_consumer PRIVATE pcl_live_cluster::keyframe)
