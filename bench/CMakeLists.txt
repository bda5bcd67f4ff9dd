# Every NAME.cpp here becomes the Google Benchmark program pcl_live_cluster_NAME.
# Benchmarks are not tests: they never run in ctest and never fail on timing.
file(GLOB PLC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${PLC_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(pcl_live_cluster_${name} ${src})
  target_link_libraries(pcl_live_cluster_${name} PRIVATE pcl_live_cluster benchmark::benchmark)
  target_compile_options(pcl_live_cluster_${name} PRIVATE ${PLC_WARNINGS})
  target_compile_definitions(pcl_live_cluster_${name} PRIVATE PLC_BENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
