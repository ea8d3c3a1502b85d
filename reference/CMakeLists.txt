# thetad::reference -- what the core is checked against: online SDRE (Schur CARE
# each cycle, plus faster honest SDRE variants) and the gain-scheduled PID baseline.
file(GLOB THETAD_REFERENCE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(NOT THETAD_REFERENCE_SOURCES)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/empty.cpp "// no sources yet\n")
  set(THETAD_REFERENCE_SOURCES ${CMAKE_CURRENT_BINARY_DIR}/empty.cpp)
endif()
add_library(thetad_reference ${THETAD_REFERENCE_SOURCES})
add_library(thetad::reference ALIAS thetad_reference)
set_target_properties(thetad_reference PROPERTIES EXPORT_NAME reference POSITION_INDEPENDENT_CODE ON)
target_include_directories(thetad_reference PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(thetad_reference PUBLIC thetad::core)
thetad_configure_target(thetad_reference)

# SLICOT oracle wrappers: used by the tests only, never installed.
if(THETAD_BUILD_VERIFY)
  find_library(SLICOT_LIBRARY NAMES slicot REQUIRED)
  file(GLOB THETAD_ORACLE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/oracle/*.cpp)
  if(NOT THETAD_ORACLE_SOURCES)
    file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/empty_oracle.cpp "// no sources yet\n")
    set(THETAD_ORACLE_SOURCES ${CMAKE_CURRENT_BINARY_DIR}/empty_oracle.cpp)
  endif()
  add_library(thetad_slicot_oracle STATIC ${THETAD_ORACLE_SOURCES})
  target_include_directories(thetad_slicot_oracle PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/oracle)
  target_link_libraries(thetad_slicot_oracle PUBLIC thetad::core PRIVATE ${SLICOT_LIBRARY} LAPACK::LAPACK)
  thetad_configure_target(thetad_slicot_oracle)
endif()
