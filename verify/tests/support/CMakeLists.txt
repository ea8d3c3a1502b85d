# Catch2 v2 main, compiled once, plus the header-only Eigen matchers.
add_library(thetad_catch_main STATIC catch_main.cpp)
target_include_directories(thetad_catch_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(thetad_catch_main PUBLIC Catch2::Catch2 Eigen3::Eigen)
thetad_configure_target(thetad_catch_main)
