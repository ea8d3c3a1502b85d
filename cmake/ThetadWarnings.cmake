# Per-target compiler settings: warnings, optional -Werror, sanitizers, coverage.
# Applied with thetad_configure_target(<target> [UNINSTRUMENTED] [TEST]) -- never as
# global flags. UNINSTRUMENTED: no sanitizer or coverage compile flags (third-party code
# such as the Catch2 main, which the sanitized, instrumented executables link as it is).
# TEST: a test executable or test-support object (verify/tests); see THETAD_TEST_NO_SANITIZE.
#
# THETAD_TEST_NO_SANITIZE: UBSan checks left out of the *test* objects of a sanitized
# build (the libraries core/ and reference/ keep all of -fsanitize=undefined). The four
# pointer checks -- null, alignment, pointer-overflow, object-size -- instrument every
# reference binding and Eigen coefficient access, and were ~36% of the compile time of a
# test translation unit (lyapunov_unit_test.cpp, 27.8 s vs 43.6 s user, compiled side by
# side, 2026-12-16); the errors they look for are still caught in the tests: an access
# through a null or out-of-bounds pointer by ASan (every object of the build), an
# out-of-range Eigen index and a misaligned fixed-size Eigen object by Eigen's own
# assertions (the sanitized build is Debug, eigen_assert on). Set it empty for the full
# set everywhere.
set(THETAD_TEST_NO_SANITIZE "null,alignment,pointer-overflow,object-size" CACHE STRING
    "UBSan checks (comma-separated) not compiled into test objects when THETAD_SANITIZE is ON")
function(thetad_configure_target target)
  cmake_parse_arguments(ARG "UNINSTRUMENTED;TEST" "" "" ${ARGN})
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(THETAD_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  # GCC 12 reports a false -Wrestrict inside std::string's char_traits at -O2
  # (GCC PR 105329, fixed in GCC 13); it is not about our code.
  target_compile_options(${target} PRIVATE
    $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>)
  if(THETAD_SANITIZE OR THETAD_COVERAGE)
    # GCC 12 at -O1 with instrumentation reports -Wmaybe-uninitialized inside Eigen's
    # fixed-size evaluators (e.g. care_residual's 9x9 products); the Release -Werror
    # build (preset ci) keeps the warning on and is clean.
    target_compile_options(${target} PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  endif()
  if(THETAD_SANITIZE)
    if(NOT ARG_UNINSTRUMENTED)
      target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
      if(ARG_TEST AND THETAD_TEST_NO_SANITIZE)
        target_compile_options(${target} PRIVATE -fno-sanitize=${THETAD_TEST_NO_SANITIZE})
      endif()
    endif()
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
  if(THETAD_COVERAGE)
    # -O1, not -O0: gcov instruments before inlining, so line counts stay exact, and
    # Eigen's fixed-size kernels run ~10x faster than at -O0 (the specs integrate ODEs).
    if(NOT ARG_UNINSTRUMENTED)
      target_compile_options(${target} PRIVATE --coverage -O1)
      # Only functions of core/ and reference/ get gcov counters (the gate measures just
      # those; oracle/ is excluded by ci/test's gcovr filter): the test bodies, GoogleTest
      # and Eigen's own code compile uninstrumented, which is faster.
      string(REPLACE "." "\\." _thetad_src_re "${PROJECT_SOURCE_DIR}")
      target_compile_options(${target} PRIVATE "-fprofile-filter-files=^${_thetad_src_re}/(core|reference)/")
    endif()
    target_link_options(${target} PRIVATE --coverage)
  endif()
endfunction()
