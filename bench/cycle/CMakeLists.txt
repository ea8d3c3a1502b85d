# Per-control-cycle benchmarks (RLV at three ascent states) and the scaling family
# (random systems, n = 4..64). Each binary carries the allocation counter (malloc-level
# interposition, verify/tests/support/alloc_counter.cpp) and the peak-throughput kernels (peak_flops.cpp).
foreach(_bench IN ITEMS cycle scaling)
  if(_bench STREQUAL "cycle")
    set(_src rlv_cycle_bench.cpp)
  else()
    set(_src scaling_bench.cpp)
  endif()
  # The malloc-level allocation counter and the ascent sweep are the tests' (one copy).
  add_executable(thetad_bench_${_bench} ${_src} peak_flops.cpp
                 ${PROJECT_SOURCE_DIR}/verify/tests/support/alloc_counter.cpp)
  target_include_directories(thetad_bench_${_bench} PRIVATE ${PROJECT_SOURCE_DIR}/verify/tests/support)
  target_link_libraries(thetad_bench_${_bench} PRIVATE thetad::reference benchmark::benchmark)
  thetad_configure_target(thetad_bench_${_bench})
  if(THETAD_BUILD_VERIFY)
    # CI smoke: every benchmark runs (at least one iteration) so none can rot; no timing
    # is asserted.
    set(_extra "")
    if(_bench STREQUAL "scaling")
      set(_extra --sizes=4,8,16)  # n = 32, 64: minutes of offline synthesis; the report runs them
    endif()
    add_test(NAME bench_smoke_${_bench}
      COMMAND thetad_bench_${_bench} --benchmark_min_time=0.00001 ${_extra})
    # A benchmark that skips with an error still exits 0: fail the smoke test on its message.
    set_tests_properties(bench_smoke_${_bench} PROPERTIES LABELS bench-smoke TIMEOUT 600
                         FAIL_REGULAR_EXPRESSION "ERROR OCCURRED")
  endif()
endforeach()
