# Google Benchmark suites (one family per question) and the benchmark report.
find_package(benchmark REQUIRED)
file(GLOB THETAD_BENCH_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_dir IN LISTS THETAD_BENCH_DIRS)
  if(IS_DIRECTORY ${_dir} AND EXISTS ${_dir}/CMakeLists.txt)
    add_subdirectory(${_dir})
  endif()
endforeach()
