# tests for `juggler tune` (tune/)
juggler_add_gtest(juggler_cmaes_tests SOURCES cmaes_test.cpp LIBS juggler_tune)
juggler_add_gtest(juggler_tune_tests SOURCES tune_test.cpp LIBS juggler_app_core)
