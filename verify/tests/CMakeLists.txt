# Shared test support (Catch2 main + Eigen matchers), then one folder per area.
# Each area folder owns its CMakeLists.txt and uses thetad_add_gtest /
# thetad_add_catch_spec (cmake/ThetadTesting.cmake).
add_subdirectory(support)
file(GLOB _areas LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT _areas)
foreach(_dir IN LISTS _areas)
  get_filename_component(_name ${_dir} NAME)
  if(IS_DIRECTORY ${_dir} AND EXISTS ${_dir}/CMakeLists.txt AND NOT _name STREQUAL "support")
    add_subdirectory(${_dir})
  endif()
endforeach()
