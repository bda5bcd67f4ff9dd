# Installs the built project into a temporary prefix, then configures, builds
# and runs against it:
#   1. tests/consumer: find_package(pcl_live_cluster), every component;
#   2. tests/consumer/keyframe: find_package(... COMPONENTS keyframe) and
#      pcl_live_cluster::keyframe alone; the program must load
#      libpcl_live_cluster_keyframe from the prefix and no VTK library;
#   3. the same program built with pkg-config (pcl_live_cluster_keyframe.pc).
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BINARY_DIR} --prefix ${prefix}
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "install into ${prefix} failed (${rc})")
endif()

# consume(NAME SOURCE_SUBDIR EXECUTABLE)
function(consume name subdir exe)
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/consumer/${subdir}
    -B ${WORK_DIR}/${name} -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release
    RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "configuring ${name} against ${prefix} failed (${rc})")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/${name} -j2 RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "building ${name} failed (${rc})")
  endif()
  run_consumer(${name} ${WORK_DIR}/${name}/${exe})
endfunction()

function(run_consumer name exe)
  execute_process(COMMAND ${exe} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  message(STATUS "${name}: ${out}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${name} ran but failed (${rc})")
  endif()
endfunction()

# The libraries a keyframe-only program loads (ldd: the whole closure).
function(check_keyframe_only name exe)
  execute_process(COMMAND ldd ${exe} RESULT_VARIABLE rc OUTPUT_VARIABLE libs ERROR_VARIABLE libs)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "ldd ${exe} failed (${rc}): ${libs}")
  endif()
  if(libs MATCHES "not found")
    message(FATAL_ERROR "${name} misses a library:\n${libs}")
  endif()
  if(libs MATCHES "libvtk")
    message(FATAL_ERROR "${name} links only pcl_live_cluster::keyframe but loads VTK:\n${libs}")
  endif()
  if(NOT libs MATCHES "libpcl_live_cluster_keyframe\\.so\\.[0-9]+ => ${prefix}/")
    message(FATAL_ERROR "${name} does not load libpcl_live_cluster_keyframe from ${prefix}:\n${libs}")
  endif()
  string(REGEX MATCHALL "libpcl_live_cluster_[a-z_]+" own "${libs}")
  list(REMOVE_DUPLICATES own)
  if(NOT own STREQUAL "libpcl_live_cluster_keyframe")
    message(FATAL_ERROR "${name} loads more than the keyframe component: ${own}")
  endif()
  string(REGEX MATCHALL "\n" lines "${libs}")
  list(LENGTH lines n)
  message(STATUS "${name}: ${n} libraries, no libvtk*, ${own} from the prefix")
endfunction()

consume(consumer "" consumer)
consume(keyframe_consumer keyframe keyframe_consumer)
check_keyframe_only(keyframe_consumer ${WORK_DIR}/keyframe_consumer/keyframe_consumer)

# pkg-config: the installed .pc files are relocatable (${pcfiledir}).
find_program(PKG_CONFIG pkg-config REQUIRED)
file(GLOB pc_dir LIST_DIRECTORIES true ${prefix}/lib*/pkgconfig ${prefix}/lib/*/pkgconfig)
set(ENV{PKG_CONFIG_PATH} "${pc_dir}")
execute_process(COMMAND ${PKG_CONFIG} --cflags --libs pcl_live_cluster_keyframe
  RESULT_VARIABLE rc OUTPUT_VARIABLE flags ERROR_VARIABLE err OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "pkg-config pcl_live_cluster_keyframe failed (${rc}): ${err}")
endif()
execute_process(COMMAND ${PKG_CONFIG} --exists pcl_live_cluster RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "pkg-config pcl_live_cluster: ${err}")
endif()
separate_arguments(flags UNIX_COMMAND "${flags}")
string(REGEX REPLACE "/pkgconfig$" "" libdir "${pc_dir}")
set(pc_exe ${WORK_DIR}/pkgconfig_consumer)
execute_process(COMMAND ${CXX} -std=c++17 -O1 ${SOURCE_DIR}/tests/consumer/main.cpp -o ${pc_exe}
  ${flags} -Wl,-rpath,${libdir} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building the consumer with pkg-config failed (${rc}):\n${out}")
endif()
run_consumer(pkgconfig_consumer ${pc_exe})
check_keyframe_only(pkgconfig_consumer ${pc_exe})
