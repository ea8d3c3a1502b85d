# Per-target compiler settings: warnings, optional -Werror, sanitizers, coverage.
# Applied with thetad_configure_target(<target>) -- never as global flags.
function(thetad_configure_target target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(THETAD_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  # GCC 12 reports a false -Wrestrict inside std::string's char_traits at -O2
  # (GCC PR 105329, fixed in GCC 13); it is not about our code.
  target_compile_options(${target} PRIVATE
    $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>)
  if(THETAD_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
  if(THETAD_COVERAGE)
    # -O1, not -O0: gcov instruments before inlining, so line counts stay exact, and
    # Eigen's fixed-size kernels run ~10x faster than at -O0 (the specs integrate ODEs).
    target_compile_options(${target} PRIVATE --coverage -O1)
    target_link_options(${target} PRIVATE --coverage)
  endif()
endfunction()
