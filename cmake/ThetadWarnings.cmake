# Per-target compiler settings: warnings, optional -Werror, sanitizers, coverage.
# Applied with thetad_configure_target(<target> [UNINSTRUMENTED]) -- never as global
# flags. UNINSTRUMENTED: no sanitizer or coverage compile flags (third-party code such as
# the Catch2 main, which the sanitized, instrumented executables link as it is).
function(thetad_configure_target target)
  cmake_parse_arguments(ARG "UNINSTRUMENTED" "" "" ${ARGN})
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
