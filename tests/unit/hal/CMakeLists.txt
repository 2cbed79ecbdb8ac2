# tests for hal (header-only): pure helpers, no sockets.
juggler_add_gtest(juggler_hal_tests SOURCES receive_age_test.cpp time_test.cpp LIBS juggler_hal)
