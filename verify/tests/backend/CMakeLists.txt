# Which BLAS/LAPACK ran (core/include/thetad/lapack_backend.hpp). ci/test runs these once per
# backend with THETAD_TEST_BACKEND naming the backend it selected via LD_LIBRARY_PATH.
thetad_add_gtest(lapack_backend_test
  SOURCES lapack_backend_test.cpp
  LIBS thetad::core
  LABELS unit)

thetad_add_gtest(backend_cli_test
  SOURCES backend_cli_test.cpp
  LIBS thetad::core
  LABELS sim cli)
target_compile_definitions(backend_cli_test PRIVATE THETAD_CLI="$<TARGET_FILE:thetad>")
add_dependencies(backend_cli_test thetad)

# Flies one small campaign under each backend (LD_LIBRARY_PATH per process) and compares the
# summaries: identical pass/fail, metrics within a stated tolerance.
thetad_add_gtest(backend_agreement_test
  SOURCES backend_agreement_test.cpp
  LIBS nlohmann_json::nlohmann_json
  LABELS campaign
  TIMEOUT 300)
target_compile_definitions(backend_agreement_test PRIVATE THETAD_CLI="$<TARGET_FILE:thetad>"
                           THETAD_LIB_MULTIARCH_DIR="/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}")
add_dependencies(backend_agreement_test thetad)
