# A separate project that consumes an installed thetad.
cmake_minimum_required(VERSION 3.25)
project(thetad_downstream LANGUAGES CXX)
find_package(thetad 0.1 CONFIG REQUIRED)
add_executable(downstream main.cpp)
target_link_libraries(downstream PRIVATE thetad::core)
