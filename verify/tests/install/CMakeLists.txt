# Install-and-consume test: stage `cmake --install` of this build tree into the
# build directory, then configure, build and run a separate downstream CMake
# project that does find_package(thetad CONFIG REQUIRED) and links thetad::core.
add_test(NAME Install.DownstreamProjectFindsPackageBuildsAndRuns
  COMMAND ${CMAKE_COMMAND}
    -DTHETAD_BUILD_DIR=${PROJECT_BINARY_DIR}
    -DSTAGE_DIR=${CMAKE_CURRENT_BINARY_DIR}/stage
    -DDOWNSTREAM_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/downstream
    -DDOWNSTREAM_BUILD=${CMAKE_CURRENT_BINARY_DIR}/downstream-build
    -DGENERATOR=${CMAKE_GENERATOR}
    -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_downstream.cmake)
set_tests_properties(Install.DownstreamProjectFindsPackageBuildsAndRuns PROPERTIES
  LABELS "install" TIMEOUT 600 RUN_SERIAL TRUE)
