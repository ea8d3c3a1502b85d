# The `thetad` command-line tool. main.cpp owns the CLI11 app; every
# subcommand lives in its own cmd_<name>.cpp and registers itself.
file(GLOB THETAD_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(thetad ${THETAD_CLI_SOURCES})
target_link_libraries(thetad PRIVATE thetad::verify CLI11::CLI11 OpenMP::OpenMP_CXX)
thetad_configure_target(thetad)
