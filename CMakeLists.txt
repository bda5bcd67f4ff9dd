cmake_minimum_required(VERSION 3.16)
# C is enabled on purpose: PCL's visualization component pulls VTK::mpi, whose
# MPI::MPI_C target needs the C language (docs/design.md section 6).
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
# visualization: only the visualization component uses it, linked privately.
find_package(PCL 1.13 REQUIRED COMPONENTS ${PCL_LIVE_CLUSTER_PCL_COMPONENTS} visualization)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs video videoio features2d)
# rgbd (contrib, libopencv-contrib-dev): the front end's odometry for RGB-D
# input without poses, linked privately (its header names no cv::rgbd type).
find_package(OpenCV 4 REQUIRED COMPONENTS rgbd)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED) # the checkpoint's CRC-32 (sequence component)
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
# pcl_live_cluster/<component>/ holds include/pcl_live_cluster/<component>/
# (+ impl/) and src/ for each stage; each component is one shared library,
# pcl_live_cluster::<component> (libpcl_live_cluster_<component>.so; the
# target in this tree is plc_<component>: the programs pcl_live_cluster_keyframe
# and pcl_live_cluster_sequence have the other name):
#   keyframe       section 2.1 (appearance, relative distance, medoid-shift,
#                  MinMaxCut, KeyframeClustering, the segmenter interface);
#                  keyframe/extensions/: the project's own (depth-edge term,
#                  LCCP segmenter)
#   sequence       section 2.2 (co-occurrence, association, MCL, ids,
#                  LiveClustering)
#   frontend       corners, tracking, RGB-D readers, depth degradation,
#                  organized projection, whole-frame preparation
#   io             keyframe PCD files, abc graphs, CSV lines
#   visualization  map renders, overlays, the headless display: the only
#                  component that links VTK (pcl_visualization)
#   evaluation     metrics, mOSD, synthetic scenes, sequence scoring
# Dependencies run one way: keyframe <- sequence; keyframe <- frontend, io;
# frontend, io <- evaluation; io <- visualization. Nothing depends on
# visualization but pcl_live_cluster::pcl_live_cluster, which links all.
# The keyframe component links no pcl_io (Debian's pcl_io loads VTK).
set(PLC_SRC ${CMAKE_CURRENT_SOURCE_DIR}/pcl_live_cluster)
set(PLC_COMPONENTS keyframe sequence frontend io visualization evaluation)
# Where the installed programs find the libraries, relative to themselves.
file(RELATIVE_PATH PLC_BIN_TO_LIB ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR})
set(PLC_APP_INSTALL_RPATH "\$ORIGIN/${PLC_BIN_TO_LIB}")

# plc_add_library(TARGET EXPORT_NAME INCLUDE_COMPONENTS SOURCES...)
function(plc_add_library target export_name include_components)
  add_library(${target} SHARED ${ARGN})
  string(REGEX REPLACE "^plc_" "pcl_live_cluster_" output_name ${target})
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${output_name})
  add_library(pcl_live_cluster::${export_name} ALIAS ${target})
  foreach(c ${include_components})
    target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${PLC_SRC}/${c}/include>)
  endforeach()
  target_include_directories(${target} PUBLIC $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  # PCL 1.13 has no namespaced targets; its per-component targets carry the
  # include directories and definitions.
  target_include_directories(${target} SYSTEM PUBLIC ${PCL_INCLUDE_DIRS})
  target_compile_options(${target} PRIVATE ${PLC_WARNINGS})
  # Each component names every library it uses: a missing one fails its link
  # (not in sanitizer builds, where only the programs link the runtime).
  if(NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize" AND NOT PCL_LIVE_CLUSTER_FUZZ)
    target_link_options(${target} PRIVATE -Wl,--no-undefined)
  endif()
  set_target_properties(${target} PROPERTIES
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR} EXPORT_NAME ${export_name}
    BUILD_RPATH "\$ORIGIN" INSTALL_RPATH "\$ORIGIN")
endfunction()

# The graph stage (MCL and mcl's file formats) is a library of its own that
# needs only Eigen and pcl_common: pcl_live_cluster_mcl then starts as fast as
# mcl itself instead of loading OpenCV, VTK and their ~200 libraries. Its
# headers are those of the sequence (MCL) and io (abc graphs) components.
plc_add_library(pcl_live_cluster_graph pcl_live_cluster_graph "sequence;io"
  ${PLC_SRC}/sequence/src/markov_clustering.cpp ${PLC_SRC}/io/src/abc_graph_io.cpp)
target_link_libraries(pcl_live_cluster_graph PUBLIC pcl_common Threads::Threads)

file(GLOB PLC_KEYFRAME_SOURCES CONFIGURE_DEPENDS
  ${PLC_SRC}/keyframe/src/*.cpp ${PLC_SRC}/keyframe/src/extensions/*.cpp)
plc_add_library(plc_keyframe keyframe keyframe ${PLC_KEYFRAME_SOURCES})
target_link_libraries(plc_keyframe PUBLIC
  pcl_common pcl_search pcl_kdtree pcl_octree pcl_features pcl_filters
  pcl_sample_consensus pcl_segmentation opencv_core opencv_imgproc Threads::Threads)
# The D * S product of medoid-shift: the serial OpenBLAS (see above), loaded
# even where the system's libopenblas.so.0 alternative is a threaded one.
target_include_directories(plc_keyframe PRIVATE ${PLC_OPENBLAS_INCLUDE_DIR})
target_link_libraries(plc_keyframe PRIVATE ${PLC_OPENBLAS_LIBRARY})
set_target_properties(plc_keyframe PROPERTIES
  BUILD_RPATH "${PLC_OPENBLAS_DIR};\$ORIGIN" INSTALL_RPATH "${PLC_OPENBLAS_DIR};\$ORIGIN")

file(GLOB PLC_SEQUENCE_SOURCES CONFIGURE_DEPENDS ${PLC_SRC}/sequence/src/*.cpp)
list(REMOVE_ITEM PLC_SEQUENCE_SOURCES ${PLC_SRC}/sequence/src/markov_clustering.cpp)
plc_add_library(plc_sequence sequence sequence ${PLC_SEQUENCE_SOURCES})
target_link_libraries(plc_sequence PUBLIC plc_keyframe pcl_live_cluster_graph)
target_link_libraries(plc_sequence PRIVATE ZLIB::ZLIB) # the checkpoint's CRC-32

file(GLOB PLC_FRONTEND_SOURCES CONFIGURE_DEPENDS ${PLC_SRC}/frontend/src/*.cpp)
plc_add_library(plc_frontend frontend frontend ${PLC_FRONTEND_SOURCES})
target_link_libraries(plc_frontend PUBLIC plc_keyframe
  pcl_io opencv_imgcodecs opencv_video opencv_features2d)
target_link_libraries(plc_frontend PRIVATE opencv_rgbd)
# The corner detector's per-pixel eigenvalue loop vectorises only when sqrt
# need not set errno (its argument is a sum of squares, never negative).
set_source_files_properties(${PLC_SRC}/frontend/src/feature_detection.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
# Live OpenNI2 cameras (OpenNI2FrameStream) through PCL's OpenNI2Grabber,
# which Debian's pcl_io is built with; its headers include OpenNI.h
# (libopenni2-dev), needed only by that one source file. Without it the
# stream reports that this build has no OpenNI2.
find_path(PLC_OPENNI2_INCLUDE_DIR OpenNI.h PATH_SUFFIXES openni2)
if(PLC_OPENNI2_INCLUDE_DIR)
  set_source_files_properties(${PLC_SRC}/frontend/src/openni2_frame_stream.cpp PROPERTIES
    INCLUDE_DIRECTORIES ${PLC_OPENNI2_INCLUDE_DIR} COMPILE_DEFINITIONS PLC_WITH_OPENNI2
    SKIP_UNITY_BUILD_INCLUSION ON)
  message(STATUS "OpenNI2 cameras: through PCL's OpenNI2Grabber (${PLC_OPENNI2_INCLUDE_DIR})")
else()
  message(STATUS "OpenNI2 cameras: not supported (OpenNI.h not found)")
endif()

file(GLOB PLC_IO_SOURCES CONFIGURE_DEPENDS ${PLC_SRC}/io/src/*.cpp)
list(REMOVE_ITEM PLC_IO_SOURCES ${PLC_SRC}/io/src/abc_graph_io.cpp)
plc_add_library(plc_io io io ${PLC_IO_SOURCES})
target_link_libraries(plc_io PUBLIC plc_keyframe pcl_live_cluster_graph pcl_io)

file(GLOB PLC_VISUALIZATION_SOURCES CONFIGURE_DEPENDS ${PLC_SRC}/visualization/src/*.cpp)
plc_add_library(plc_visualization visualization visualization ${PLC_VISUALIZATION_SOURCES})
target_link_libraries(plc_visualization PUBLIC plc_io plc_keyframe)
# Off-screen map renders (map_render.cpp registers its VTK modules itself;
# libX11 is opened at run time by headless_display.cpp).
target_link_libraries(plc_visualization PRIVATE
  opencv_imgcodecs opencv_videoio pcl_visualization ${VTK_LIBRARIES} ${CMAKE_DL_LIBS})

file(GLOB PLC_EVALUATION_SOURCES CONFIGURE_DEPENDS ${PLC_SRC}/evaluation/src/*.cpp)
plc_add_library(plc_evaluation evaluation evaluation ${PLC_EVALUATION_SOURCES})
target_link_libraries(plc_evaluation PUBLIC
  plc_frontend plc_io plc_keyframe)

set(PLC_LIBRARY_TARGETS pcl_live_cluster_graph)
foreach(c ${PLC_COMPONENTS})
  list(APPEND PLC_LIBRARY_TARGETS plc_${c})
endforeach()

# Everything: what the apps, tests and the package's default link.
add_library(pcl_live_cluster INTERFACE)
add_library(pcl_live_cluster::pcl_live_cluster ALIAS pcl_live_cluster)
target_link_libraries(pcl_live_cluster INTERFACE ${PLC_LIBRARY_TARGETS})
set_target_properties(pcl_live_cluster PROPERTIES EXPORT_NAME pcl_live_cluster)

install(TARGETS ${PLC_LIBRARY_TARGETS} pcl_live_cluster EXPORT pcl_live_clusterTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(c ${PLC_COMPONENTS})
  install(DIRECTORY ${PLC_SRC}/${c}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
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

# pkg-config: pcl_live_cluster_<component>.pc each, pcl_live_cluster.pc for all
# (relocatable: the prefix is found from the file's own folder).
file(RELATIVE_PATH PLC_PC_TO_PREFIX ${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
string(REGEX REPLACE "/$" "" PLC_PC_TO_PREFIX "${PLC_PC_TO_PREFIX}")
set(PLC_PC_REQUIRES_keyframe pcl_segmentation pcl_features pcl_filters pcl_sample_consensus
  pcl_octree pcl_kdtree pcl_search pcl_common)
# opencv4.pc's Libs name every OpenCV module, opencv_viz (VTK) too: only its
# Cflags are taken, and the two modules the headers use are named.
set(PLC_PC_REQUIRES_PRIVATE_keyframe opencv4)
set(PLC_PC_LIBS_keyframe -lopencv_core -lopencv_imgproc)
set(PLC_PC_REQUIRES_sequence pcl_live_cluster_keyframe)
set(PLC_PC_REQUIRES_frontend pcl_live_cluster_keyframe pcl_io)
set(PLC_PC_REQUIRES_io pcl_live_cluster_keyframe pcl_io)
set(PLC_PC_REQUIRES_visualization pcl_live_cluster_io)
set(PLC_PC_REQUIRES_evaluation pcl_live_cluster_frontend pcl_live_cluster_io)
set(PLC_PC_LIBS_sequence -lpcl_live_cluster_graph)
set(PLC_PC_LIBS_io -lpcl_live_cluster_graph)
set(PLC_PC_DESCRIPTION_keyframe "the keyframe stage")
set(PLC_PC_DESCRIPTION_sequence "the sequence stage (co-occurrence, MCL, LiveClustering)")
set(PLC_PC_DESCRIPTION_frontend "the front end (corners, tracking, RGB-D readers)")
set(PLC_PC_DESCRIPTION_io "keyframe files, abc graphs, CSV")
set(PLC_PC_DESCRIPTION_visualization "map renders and overlays (VTK)")
set(PLC_PC_DESCRIPTION_evaluation "metrics, mOSD, synthetic scenes")
foreach(c ${PLC_COMPONENTS} pcl_live_cluster)
  if(c STREQUAL "pcl_live_cluster")
    set(PLC_PC_NAME pcl_live_cluster)
    set(PLC_PC_DESCRIPTION "every component")
    string(REPLACE ";" " " PLC_PC_REQUIRES "${PLC_PC_ALL}")
    set(PLC_PC_REQUIRES_PRIVATE "")
    set(PLC_PC_LIBS "")
  else()
    set(PLC_PC_NAME pcl_live_cluster_${c})
    set(PLC_PC_DESCRIPTION "${PLC_PC_DESCRIPTION_${c}}")
    string(REPLACE ";" " " PLC_PC_REQUIRES "${PLC_PC_REQUIRES_${c}}")
    string(REPLACE ";" " " PLC_PC_REQUIRES_PRIVATE "${PLC_PC_REQUIRES_PRIVATE_${c}}")
    string(REPLACE ";" " " PLC_PC_LIBS "-lpcl_live_cluster_${c};${PLC_PC_LIBS_${c}}")
    list(APPEND PLC_PC_ALL pcl_live_cluster_${c})
  endif()
  string(STRIP "${PLC_PC_LIBS}" PLC_PC_LIBS)
  configure_file(cmake/pcl_live_cluster.pc.in ${CMAKE_CURRENT_BINARY_DIR}/pkgconfig/${PLC_PC_NAME}.pc @ONLY)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/pkgconfig/${PLC_PC_NAME}.pc
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endforeach()

# ---------------------------------------------------------------- package
# cpack -G DEB (in the build folder) makes pcl-live-cluster_<version>_<arch>.deb
# installing into /usr; its Depends are computed by dpkg-shlibdeps (dpkg-dev)
# from the libraries the programs and libraries load.
set(CPACK_PACKAGE_NAME pcl-live-cluster)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Live feature clustering (Angeli & Davison, BMVC 2010) for PCL")
set(CPACK_PACKAGE_CONTACT "pcl_live_cluster maintainers <pcl-live-cluster@localhost>")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# The keyframe component loads the serial OpenBLAS (its RUNPATH), which
# dpkg-shlibdeps names by the virtual libopenblas0 only.
set(CPACK_DEBIAN_PACKAGE_DEPENDS libopenblas0-serial)
# The package's own libraries, which dpkg-shlibdeps must not look up in dpkg.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS ${CMAKE_CURRENT_BINARY_DIR})
include(CPack)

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
