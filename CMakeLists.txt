cmake_minimum_required(VERSION 3.16)
# C is enabled on purpose: PCL's visualization component pulls VTK::mpi, whose
# MPI::MPI_C target needs the C language (DESIGN.md section 6).
project(pcl_live_cluster VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(PCL_LIVE_CLUSTER_BUILD_TESTS "Build the gtest suites" ON)
option(PCL_LIVE_CLUSTER_BUILD_APPS "Build the command-line apps" ON)
option(PCL_LIVE_CLUSTER_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(PCL_LIVE_CLUSTER_PACKAGE_TEST "Test the installed CMake package with a consumer project (off in sanitizer builds)" ON)
option(PCL_LIVE_CLUSTER_FUZZ "Build the libFuzzer targets of fuzz/ (clang; instruments the library)" OFF)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The components the library's public headers need; the exported package config
# asks for the same list (cmake/pcl_live_clusterConfig.cmake.in).
set(PCL_LIVE_CLUSTER_PCL_COMPONENTS common io search kdtree octree features filters sample_consensus segmentation)
# visualization: only the map render uses it, linked privately.
find_package(PCL 1.13 REQUIRED COMPONENTS ${PCL_LIVE_CLUSTER_PCL_COMPONENTS} visualization)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs video features2d)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED) # the checkpoint's CRC-32
# The D * S product of medoid-shift dominates the keyframe stage. Debian's
# OpenBLAS picks AVX2 / AVX-512 kernels at run time while the rest of the
# code stays at the baseline ISA, as PCL is; the serial build keeps the
# result independent of any thread setting.
set(PLC_OPENBLAS_DIR /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/openblas-serial)
find_library(PLC_OPENBLAS_LIBRARY openblas PATHS ${PLC_OPENBLAS_DIR} NO_DEFAULT_PATH REQUIRED)
find_path(PLC_OPENBLAS_INCLUDE_DIR cblas.h
  PATHS /usr/include/${CMAKE_LIBRARY_ARCHITECTURE}/openblas-serial NO_DEFAULT_PATH REQUIRED)

set(PLC_WARNINGS -Wall -Wextra -Wpedantic)

# Optional: pcl_live_cluster_mcl_mpi, MCL across MPI ranks on CombBLAS (Debian
# libcombblas-dev, libopenmpi-dev, openmpi-bin). Everything else builds
# without them; the option defaults to ON where both are found.
find_package(MPI QUIET COMPONENTS CXX)
find_package(CombBLAS QUIET)
if(MPI_CXX_FOUND AND CombBLAS_FOUND)
  set(PLC_MPI_DEFAULT ON)
else()
  set(PLC_MPI_DEFAULT OFF)
endif()
option(PLC_WITH_MPI "Build pcl_live_cluster_mcl_mpi (needs CombBLAS and MPI)" ${PLC_MPI_DEFAULT})
if(PLC_WITH_MPI AND NOT (MPI_CXX_FOUND AND CombBLAS_FOUND))
  message(FATAL_ERROR "PLC_WITH_MPI=ON needs CombBLAS and MPI (Debian: libcombblas-dev libopenmpi-dev openmpi-bin)")
endif()
if(PLC_WITH_MPI)
  find_program(PLC_MPIEXEC NAMES mpirun mpiexec HINTS ${MPIEXEC_EXECUTABLE})
  message(STATUS "pcl_live_cluster_mcl_mpi: CombBLAS ${CombBLAS_VERSION}, MPI ${MPI_CXX_VERSION}, launcher ${PLC_MPIEXEC}")
else()
  message(STATUS "pcl_live_cluster_mcl_mpi: not built (CombBLAS / MPI not found or PLC_WITH_MPI=OFF)")
endif()

# ---------------------------------------------------------------- libraries
# The graph stage (MCL and mcl's file formats) is a library of its own that
# needs only Eigen and pcl_common: pcl_live_cluster_mcl then starts as fast as
# mcl itself instead of loading OpenCV, VTK and their ~200 libraries.
set(PLC_MCL_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/pcl_live_cluster/src/markov_clustering.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/pcl_live_cluster/src/abc_graph_io.cpp)
add_library(pcl_live_cluster_graph SHARED ${PLC_MCL_SOURCES})
add_library(pcl_live_cluster::pcl_live_cluster_graph ALIAS pcl_live_cluster_graph)
target_include_directories(pcl_live_cluster_graph PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/pcl_live_cluster/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(pcl_live_cluster_graph SYSTEM PUBLIC ${PCL_INCLUDE_DIRS})
target_link_libraries(pcl_live_cluster_graph PUBLIC pcl_common Threads::Threads)
target_compile_options(pcl_live_cluster_graph PRIVATE ${PLC_WARNINGS})
set_target_properties(pcl_live_cluster_graph PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR} EXPORT_NAME pcl_live_cluster_graph)

file(GLOB PLC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/pcl_live_cluster/src/*.cpp)
list(REMOVE_ITEM PLC_SOURCES ${PLC_MCL_SOURCES})
add_library(pcl_live_cluster SHARED ${PLC_SOURCES})
add_library(pcl_live_cluster::pcl_live_cluster ALIAS pcl_live_cluster)
target_include_directories(pcl_live_cluster PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/pcl_live_cluster/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# PCL 1.13 has no namespaced targets; its per-component targets carry the
# include directories and definitions.
target_include_directories(pcl_live_cluster SYSTEM PUBLIC ${PCL_INCLUDE_DIRS})
target_link_libraries(pcl_live_cluster PUBLIC
  pcl_common pcl_io pcl_search pcl_kdtree pcl_octree pcl_features pcl_filters
  pcl_sample_consensus pcl_segmentation
  opencv_core opencv_imgproc opencv_imgcodecs opencv_video opencv_features2d Threads::Threads
  pcl_live_cluster_graph)
target_compile_options(pcl_live_cluster PRIVATE ${PLC_WARNINGS})
# The corner detector's per-pixel eigenvalue loop vectorises only when sqrt
# need not set errno (its argument is a sum of squares, never negative).
set_source_files_properties(pcl_live_cluster/src/feature_detection.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
target_include_directories(pcl_live_cluster PRIVATE ${PLC_OPENBLAS_INCLUDE_DIR})
target_link_libraries(pcl_live_cluster PRIVATE ${PLC_OPENBLAS_LIBRARY})
target_link_libraries(pcl_live_cluster PRIVATE ZLIB::ZLIB)
# Off-screen map renders (map_render.cpp registers its VTK modules itself;
# libX11 is opened at run time by headless_display.cpp).
target_link_libraries(pcl_live_cluster PRIVATE pcl_visualization ${VTK_LIBRARIES} ${CMAKE_DL_LIBS})
# Load the serial OpenBLAS even where the system's libopenblas.so.0
# alternative is a threaded one.
set_target_properties(pcl_live_cluster PROPERTIES
  BUILD_RPATH "${PLC_OPENBLAS_DIR};\$ORIGIN" INSTALL_RPATH "${PLC_OPENBLAS_DIR};\$ORIGIN")
set_target_properties(pcl_live_cluster PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  EXPORT_NAME pcl_live_cluster)

install(TARGETS pcl_live_cluster pcl_live_cluster_graph EXPORT pcl_live_clusterTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY pcl_live_cluster/include/pcl_live_cluster
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT pcl_live_clusterTargets NAMESPACE pcl_live_cluster::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pcl_live_cluster)
configure_package_config_file(cmake/pcl_live_clusterConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/pcl_live_clusterConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pcl_live_cluster)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/pcl_live_clusterConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/pcl_live_clusterConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/pcl_live_clusterConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pcl_live_cluster)

# ---------------------------------------------------------------- apps
# Every apps/NAME.cpp becomes the program pcl_live_cluster_NAME.
if(PCL_LIVE_CLUSTER_BUILD_APPS)
  add_subdirectory(apps)
endif()

if(PCL_LIVE_CLUSTER_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(PCL_LIVE_CLUSTER_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# Last: fuzz/ adds sanitizer options to the library targets defined above.
if(PCL_LIVE_CLUSTER_FUZZ)
  add_subdirectory(fuzz)
endif()
