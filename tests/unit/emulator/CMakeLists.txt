# tests for the emulator's own parts (emulator/)
juggler_add_gtest(juggler_emulator_tests
  SOURCES
    link_faults_test.cpp
    ball_faults_test.cpp
    rt_pacer_test.cpp
    quality_fault_test.cpp
  LIBS juggler_emu_faults)
juggler_label_gtest(juggler_emulator_tests driver)

# The emulator's config (needs the whole emulator library: drivers, sim, cfg).
if(TARGET juggler_emu)
  juggler_add_gtest(juggler_emulator_config_tests
    SOURCES emulator_config_test.cpp emulator_summary_test.cpp
    LIBS juggler_emu nlohmann_json::nlohmann_json)
  juggler_label_gtest(juggler_emulator_config_tests driver)
endif()
