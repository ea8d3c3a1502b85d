# The verification suite: simulation library, the thetad CLI, and the tests.
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)

add_subdirectory(lib)
add_subdirectory(cli)
add_subdirectory(tests)
