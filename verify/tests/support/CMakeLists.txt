# Catch2 v2 main, compiled once, plus the header-only Eigen matchers.
add_library(thetad_catch_main STATIC catch_main.cpp)
target_include_directories(thetad_catch_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(thetad_catch_main PUBLIC Catch2::Catch2 Eigen3::Eigen)
# Catch2's own runner: not our code, so no sanitizer or gcov instrumentation (it is the
# slowest file of the instrumented build otherwise); the specs linking it are instrumented.
thetad_configure_target(thetad_catch_main UNINSTRUMENTED)
# Only the specs (label spec) link it: out of `all` where they are not built (preset ci).
if(NOT THETAD_CORE_TESTS)
  set_target_properties(thetad_catch_main PROPERTIES EXCLUDE_FROM_ALL ON)
endif()

# The malloc-level heap-allocation counter (alloc_counter.hpp). An OBJECT library, so the
# interposed malloc family is always linked into the test executable that uses it.
add_library(thetad_alloc_counter OBJECT alloc_counter.cpp)
target_include_directories(thetad_alloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
thetad_configure_target(thetad_alloc_counter TEST)
