# tests for app (the composition root)
juggler_add_gtest(juggler_app_tests SOURCES composition_test.cpp LIBS juggler_app)
