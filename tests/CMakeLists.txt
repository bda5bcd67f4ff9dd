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

# Test tiers, as ctest labels (ctest -L / -LE):
#   realdata  reads ../shared/data (mOSD, kitchen, realsense-box ...);
#   slow      accuracy sweeps on generated data (70 graphs against mcl, the
#             degradation sweep, whole synthetic sequences, the masks'
#             fusion figures, the incremental stage against from scratch,
#             the odometry's accuracy on synthetic paths);
#   app       runs the built programs (exit codes, messages, files);
#   unit      everything else;
#   package   the installed package and the .deb (at the end of this file).
# The sanitizer trees run unit + app (.ci/sanitizers.sh): the accuracy tiers
# exercise the same code on more data and find no memory errors there, at
# ten times the Release cost. Lists are test-name patterns ('*' wildcards,
# matched by assign_tiers.cmake after one listing of each executable); the
# first tier that matches wins (a name containing RealData, or ending in OnMosdScenes or
# OnRealScenes, is realdata). A test that reads ../shared/data outside the
# realdata tier fails (plc_test::sharedData checks PLC_TEST_TIER), so this
# list cannot drift from the code.
set(PLC_REALDATA_TESTS
  MosdRealScenes.* RealSenseBox.* Determinism.Kitchen* SequenceApp.RealKitchen*
  DegradedSequences.Kitchen* FeatureTracker.Kitchen* RgbdSequenceKitchen.*
  RgbdSequence7Scenes.JpegColour* KeyframeApp.RealOrganizedScene*
  *.*OnMosdScenes *.*OnRealScenes *RealData*)
set(PLC_SLOW_TESTS
  DegradedSequences.* MarkovClusteringReference.RandomGraphs
  MarkovClusteringReference.SelectionAndRecovery MarkovClusteringReference.CooccurrenceLikeGraphs
  MarkovClusteringReference.ThreadCountDoesNotMatter SequenceAppMethods.*
  SequenceEvaluation.GeneratedSceneEndToEnd SyntheticScene.EveryObjectIsVisible*
  SyntheticScene.BackProjectedDepth* KeyframeApp.BigUnorganizedCloudIsSubsampledAndClustered
  IncrementalMarkovClustering.AStreamStaysCloseToFromScratchMclAtEveryCheckpoint
  MaskSequenceApp.NoisyMasksFuse* MaskSequenceApp.MergedNeighboursAreSeparated*
  LiveClusteringIncremental.LiveRunsRecluster* HardTabletop.EveryKindRenders*
  RgbdOdometry.SyntheticSequenceWithoutPosesClustersAsThePosedRun
  RgbdOdometry.MillimetresOfPoseNoiseKeepThePersistentClusters
  RgbdOdometry.OdometryOnKeepsTheGivenPosesAsTruth)
set(PLC_APP_TESTS *App*.* *.*App* CrashSafety.* InputBounds.*)

file(GLOB PLC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# The MPI program's test (MclMpiApp.*, tier app) exists only where the
# program is built (PLC_WITH_MPI); it starts it with the launcher found.
if(NOT PLC_WITH_MPI)
  list(REMOVE_ITEM PLC_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_mcl_mpi.cpp)
endif()
# One precompiled header of the third-party headers every test includes
# (gtest, PCL's cloud and I/O, Eigen, OpenCV core), built once and reused by
# every test executable: parsing them is a third of a test's compile time, in
# each of the three build trees of ./run_tests.sh. Not for test_header_only,
# which defines PCL_NO_PRECOMPILE before its first PCL header.
option(PLC_PRECOMPILED_TEST_HEADERS "Compile the tests with one precompiled header" ON)
set(PLC_TEST_PCH_HEADERS
  <gtest/gtest.h> <pcl/point_types.h> <pcl/point_cloud.h> <pcl/pcl_base.h> <pcl/io/pcd_io.h>
  <pcl/console/print.h> <pcl/search/kdtree.h> <Eigen/Core> <Eigen/Geometry> <Eigen/Sparse>
  <opencv2/core.hpp> <opencv2/imgproc.hpp> <filesystem> <fstream> <map> <memory> <sstream>
  <string> <vector>)
# The header is built by a program of its own (no test in it): reused from
# a test, it would make every other test depend on that one, and the TSan
# tree, which builds three suites, would build and run a fourth.
if(PLC_PRECOMPILED_TEST_HEADERS)
  add_executable(plc_test_pch_owner pch_owner.cpp)
  target_link_libraries(plc_test_pch_owner PRIVATE pcl_live_cluster plc_test_support GTest::gtest_main)
  target_compile_options(plc_test_pch_owner PRIVATE ${PLC_WARNINGS})
  target_precompile_headers(plc_test_pch_owner PRIVATE ${PLC_TEST_PCH_HEADERS})
endif()
foreach(src ${PLC_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE pcl_live_cluster plc_test_support GTest::gtest_main)
  target_compile_options(${name} PRIVATE ${PLC_WARNINGS})
  if(PLC_PRECOMPILED_TEST_HEADERS AND NOT name STREQUAL "test_header_only")
    target_precompile_headers(${name} REUSE_FROM plc_test_pch_owner)
  endif()
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
    TEST_LIST ${name}_TESTS
    PROPERTIES ENVIRONMENT "PLC_APP_DIR=${PROJECT_BINARY_DIR}/apps"
    DISCOVERY_TIMEOUT 60)
  # The tiers, after the discovered tests (assign_tiers.cmake).
  set(tier_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_tiers.cmake)
  file(WRITE ${tier_file}
    "set(PLC_TIER_TESTS \${${name}_TESTS})\n"
    "set(PLC_TIER_PATTERNS_realdata [==[${PLC_REALDATA_TESTS}]==])\n"
    "set(PLC_TIER_PATTERNS_slow [==[${PLC_SLOW_TESTS}]==])\n"
    "set(PLC_TIER_PATTERNS_app [==[${PLC_APP_TESTS}]==])\n"
    "include(${CMAKE_CURRENT_SOURCE_DIR}/assign_tiers.cmake)\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${tier_file})
endforeach()
# fuzz/fuzz_targets.h: the checkpoint CRC is zlib's crc32_z.
target_link_libraries(test_fuzz_regressions PRIVATE ZLIB::ZLIB)
target_link_libraries(test_input_bounds PRIVATE ZLIB::ZLIB)
# The kitchen run's overlay video is read back with cv::VideoCapture.
target_link_libraries(test_live_clustering PRIVATE opencv_videoio)
if(PLC_WITH_MPI)
  target_compile_definitions(test_mcl_mpi PRIVATE PLC_MPIEXEC="${PLC_MPIEXEC}")
  target_compile_definitions(test_docs PRIVATE PLC_HAVE_MCL_MPI=1)
endif()

# The installed package (label "package"; run by ./run_tests.sh, not by its
# --quick): package_consumer installs into a temporary prefix and builds
# separate projects against it (every component; the keyframe component alone,
# which must load no VTK; pkg-config); package_deb builds the .deb with cpack,
# unpacks it with dpkg -x into a fresh folder and runs the programs from there
# with nothing but the system's libraries.
if(PCL_LIVE_CLUSTER_PACKAGE_TEST)
  add_test(NAME package_consumer
    COMMAND ${CMAKE_COMMAND}
      -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
      -DWORK_DIR=${PROJECT_BINARY_DIR}/package_consumer_test -DCXX=${CMAKE_CXX_COMPILER}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
  add_test(NAME package_deb
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/run_deb_test.sh
      ${PROJECT_BINARY_DIR} ${PROJECT_BINARY_DIR}/package_deb_test)
  set_tests_properties(package_consumer package_deb PROPERTIES LABELS package TIMEOUT 600)
endif()
