# Included by ctest after an executable's discovered tests (see
# tests/CMakeLists.txt): gives each test of PLC_TIER_TESTS its tier as a label
# and as PLC_TEST_TIER, the first of realdata, slow, app, unit whose gtest
# filter patterns (PLC_TIER_PATTERNS_<tier>, '*' and '?' wildcards) match its
# name. One listing of each executable instead of one per tier: under ASan
# every listing loads PCL and VTK, about a second.
function(plc_pattern_regex out pattern)
  # Test names hold letters, digits, '_', '.' and '/': only '.' needs escaping.
  string(REPLACE "." "\\." re "${pattern}")
  string(REPLACE "*" ".*" re "${re}")
  string(REPLACE "?" "." re "${re}")
  set(${out} "^${re}$" PARENT_SCOPE)
endfunction()

foreach(test IN LISTS PLC_TIER_TESTS)
  set(tier unit)
  foreach(candidate realdata slow app)
    foreach(pattern IN LISTS PLC_TIER_PATTERNS_${candidate})
      plc_pattern_regex(re "${pattern}")
      if(test MATCHES "${re}")
        set(tier ${candidate})
        break()
      endif()
    endforeach()
    if(NOT tier STREQUAL "unit")
      break()
    endif()
  endforeach()
  set_tests_properties("${test}" PROPERTIES LABELS ${tier}
                       ENVIRONMENT_MODIFICATION "PLC_TEST_TIER=set:${tier}")
endforeach()
