# tests for `juggler posture` (posture/)
juggler_add_gtest(juggler_posture_tests SOURCES posture_test.cpp
  LIBS juggler_posture juggler_sim juggler_cfg)
