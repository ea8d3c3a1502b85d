# Test helpers. Every test executable is registered with ctest test-by-test
# (gtest_discover_tests / catch_discover_tests) and carries labels:
#   unit    -- GoogleTest unit tests of core/ and reference/ (also run under ASan+UBSan+gcov)
#   spec    -- Catch2 verification specs of core/ and reference/ (also under coverage)
#   data    -- checks of the shipped data files against published values (release run)
#   sim, campaign, cli, bench-smoke, install -- the rest of the suite
#   slow    -- excluded from ci/test
find_package(GTest REQUIRED)
find_package(Catch2 2 REQUIRED)
include(GoogleTest)
include(Catch)

# THETAD_CORE_TESTS=OFF (preset `ci`) leaves the `unit` and `spec` executables out of
# `all` and out of ctest: ci/test runs them in its ASan+UBSan+gcov build (preset `check`)
# instead, so no test translation unit is compiled twice on the CI machine.
option(THETAD_CORE_TESTS "Build and register the unit tests and specs (labels unit, spec) in this tree" ON)

# Aggregate targets so the sanitizer and coverage builds compile only what they run:
#   thetad_unit_tests -- every test executable labelled `unit`
#   thetad_core_tests -- every test executable labelled `unit` or `spec`
add_custom_target(thetad_unit_tests)
add_custom_target(thetad_core_tests)
# True when a test with these labels is built and registered in this tree.
function(_thetad_test_enabled labels out)
  set(enabled TRUE)
  if(NOT THETAD_CORE_TESTS AND ("unit" IN_LIST labels OR "spec" IN_LIST labels))
    set(enabled FALSE)
  endif()
  set(${out} ${enabled} PARENT_SCOPE)
endfunction()

function(_thetad_register_aggregate name labels)
  if("unit" IN_LIST labels)
    add_dependencies(thetad_unit_tests ${name})
    add_dependencies(thetad_core_tests ${name})
  elseif("spec" IN_LIST labels)
    add_dependencies(thetad_core_tests ${name})
  endif()
endfunction()

# The executable of a test: built in `all` and registered only when its labels are
# enabled (THETAD_CORE_TESTS); sets <enabled>, ARG_TIMEOUT (default 300 s) and ARG_COST
# in the caller. Used by thetad_add_gtest and thetad_add_catch_spec.
# COST: ctest's scheduling weight (ctest -j starts higher-cost tests first when it has no
# timing data yet, i.e. on every fresh clone). Give it, in seconds, to an executable whose
# tests take tens of seconds, so the long ones do not start last and leave one core idle;
# default 0.
macro(_thetad_test_executable name framework_libs)
  cmake_parse_arguments(ARG "" "TIMEOUT;COST" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  if(NOT ARG_COST)
    set(ARG_COST 0)
  endif()
  _thetad_test_enabled("${ARG_LABELS}" enabled)
  if(enabled)
    add_executable(${name} ${ARG_SOURCES})
  else()
    add_executable(${name} EXCLUDE_FROM_ALL ${ARG_SOURCES})
  endif()
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} ${framework_libs})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/verify/tests/support)
  target_compile_definitions(${name} PRIVATE THETAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  thetad_configure_target(${name} TEST)
  _thetad_register_aggregate(${name} "${ARG_LABELS}")
endmacro()

# thetad_add_gtest(<name> SOURCES ... [LIBS ...] [LABELS ...] [TIMEOUT s] [COST s])
function(thetad_add_gtest name)
  _thetad_test_executable(${name} "GTest::gtest;GTest::gtest_main;GTest::gmock" ${ARGN})
  if(NOT enabled)
    return()
  endif()
  gtest_discover_tests(${name}
    DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT} COST ${ARG_COST}
               ENVIRONMENT "THETAD_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

# thetad_add_catch_spec(<name> SOURCES ... [LIBS ...] [LABELS ...] [TIMEOUT s] [COST s])
# Links the shared Catch2 main and the Eigen matchers (verify/tests/support).
function(thetad_add_catch_spec name)
  _thetad_test_executable(${name} thetad_catch_main ${ARGN})
  if(NOT enabled)
    return()
  endif()
  catch_discover_tests(${name}
    PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT} COST ${ARG_COST}
               ENVIRONMENT "THETAD_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()
