# libFuzzer targets (PCL_LIVE_CLUSTER_FUZZ=ON, clang only):
#   cmake -S . -B build/fuzz -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
#     -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPCL_LIVE_CLUSTER_FUZZ=ON \
#     -DPCL_LIVE_CLUSTER_BUILD_APPS=OFF -DPCL_LIVE_CLUSTER_BUILD_BENCH=OFF
#   cmake --build build/fuzz --target plc_fuzzers     (+ test_fuzz_regressions)
#   fuzz/check_fuzzers.sh build/fuzz     (CI: regressions, seeds, fixed runs and seed)
#   fuzz/run_fuzzers.sh build/fuzz 600    (the open-ended search, random seeds)
# The library of such a build is instrumented (coverage, ASan, UBSan): use it
# for fuzzing and for the regression test under the sanitizers, not as a
# release build.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "PCL_LIVE_CLUSTER_FUZZ needs clang (libFuzzer); the fuzz targets are not built")
  return()
endif()

# UBSan findings abort, so libFuzzer reports them as crashes.
set(PLC_FUZZ_SANITIZERS address,undefined)
set(PLC_FUZZ_NO_RECOVER -fno-sanitize-recover=undefined)

# The libraries are instrumented for coverage and the sanitizers too (the
# executables link the libFuzzer and sanitizer runtimes).
foreach(lib ${PLC_LIBRARY_TARGETS})
  target_compile_options(${lib} PRIVATE
    $<$<BOOL:${PCL_LIVE_CLUSTER_FUZZ}>:-fsanitize=fuzzer-no-link,${PLC_FUZZ_SANITIZERS};${PLC_FUZZ_NO_RECOVER};-fno-omit-frame-pointer>)
  # PUBLIC: whatever links the instrumented library (tests, apps of this
  # build) gets the sanitizer runtimes too; not exported to installed packages.
  target_link_options(${lib} PUBLIC
    $<BUILD_INTERFACE:$<$<BOOL:${PCL_LIVE_CLUSTER_FUZZ}>:-fsanitize=${PLC_FUZZ_SANITIZERS}>>)
endforeach()

set(PLC_FUZZ_TARGETS fuzz_keyframe_pcd fuzz_abc_graph fuzz_checkpoint)
foreach(name ${PLC_FUZZ_TARGETS})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE pcl_live_cluster ZLIB::ZLIB) # ZLIB: crc32_z
  target_compile_options(${name} PRIVATE
    -fsanitize=fuzzer,${PLC_FUZZ_SANITIZERS} ${PLC_FUZZ_NO_RECOVER} -fno-omit-frame-pointer ${PLC_WARNINGS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,${PLC_FUZZ_SANITIZERS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()
add_custom_target(plc_fuzzers DEPENDS ${PLC_FUZZ_TARGETS})

# Writes the seed corpora (fuzz/corpus/) with the library: fuzz_make_seeds DIR
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE pcl_live_cluster)
target_compile_options(fuzz_make_seeds PRIVATE ${PLC_WARNINGS})
set_target_properties(fuzz_make_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
