# Every test_NAME.cpp here is one gtest executable registered with ctest.
# Tests that read ../shared/data find it through PLC_SHARED_DATA; they skip
# with a message where it is absent, and fail where CI=true.
find_package(GTest REQUIRED)
include(GoogleTest)
get_filename_component(PLC_SHARED_DATA_DEFAULT ${PROJECT_SOURCE_DIR}/../shared/data ABSOLUTE)
set(PLC_SHARED_DATA ${PLC_SHARED_DATA_DEFAULT} CACHE PATH "Real datasets (../shared/data)")

add_library(plc_test_support INTERFACE)
target_include_directories(plc_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(plc_test_support INTERFACE
  PLC_SHARED_DATA="${PLC_SHARED_DATA}"
  PLC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PLC_BINARY_DIR="${PROJECT_BINARY_DIR}")

file(GLOB PLC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${PLC_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE pcl_live_cluster plc_test_support GTest::gtest_main)
  target_compile_options(${name} PRIVATE ${PLC_WARNINGS})
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
    PROPERTIES ENVIRONMENT "PLC_APP_DIR=${PROJECT_BINARY_DIR}/apps" DISCOVERY_TIMEOUT 60)
endforeach()

# The installed package works for a separate project: install into a temporary
# prefix, then configure and build a tiny consumer against it.
if(PCL_LIVE_CLUSTER_PACKAGE_TEST)
add_test(NAME package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${PROJECT_BINARY_DIR}/package_consumer_test
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
endif()
