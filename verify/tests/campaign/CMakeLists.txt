# Campaign tests (issue 5). Unit tests of the campaign pieces (seeds, summary,
# atomic files, progress, config) and end-to-end tests that run the `thetad` CLI
# (path passed as THETAD_CLI). Label `slow`: the default campaign (not in CI).
thetad_add_gtest(campaign_unit_test
  SOURCES seeds_test.cpp summary_test.cpp atomic_file_test.cpp progress_test.cpp config_test.cpp
  LIBS thetad::verify
  LABELS campaign
  TIMEOUT 120)

thetad_add_gtest(campaign_cli_test
  SOURCES campaign_cli_test.cpp campaign_designs_test.cpp
  LIBS thetad::verify
  LABELS campaign cli
  TIMEOUT 120)
target_compile_definitions(campaign_cli_test PRIVATE THETAD_CLI="$<TARGET_FILE:thetad>")
add_dependencies(campaign_cli_test thetad)

thetad_add_gtest(campaign_slow_test
  SOURCES campaign_slow_test.cpp
  LIBS thetad::verify
  LABELS slow
  TIMEOUT 1200)
target_compile_definitions(campaign_slow_test PRIVATE THETAD_CLI="$<TARGET_FILE:thetad>")
add_dependencies(campaign_slow_test thetad)
