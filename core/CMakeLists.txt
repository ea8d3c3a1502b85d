# thetad::core -- the theta-D method. Depends on Eigen and LAPACK only.
file(GLOB THETAD_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(NOT THETAD_CORE_SOURCES)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/empty.cpp "// no sources yet\n")
  set(THETAD_CORE_SOURCES ${CMAKE_CURRENT_BINARY_DIR}/empty.cpp)
endif()
add_library(thetad_core ${THETAD_CORE_SOURCES})
add_library(thetad::core ALIAS thetad_core)
set_target_properties(thetad_core PROPERTIES EXPORT_NAME core POSITION_INDEPENDENT_CODE ON)
target_include_directories(thetad_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(thetad_core PUBLIC cxx_std_20)
target_link_libraries(thetad_core PUBLIC Eigen3::Eigen PRIVATE LAPACK::LAPACK ${CMAKE_DL_LIBS})  # dl: lapack_backend.cpp
thetad_configure_target(thetad_core)
