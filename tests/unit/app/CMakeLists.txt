# tests for app (the composition root)
juggler_add_gtest(juggler_app_tests SOURCES composition_test.cpp LIBS juggler_app)
juggler_add_gtest(juggler_app_verdict_tests SOURCES verdict_campaign_test.cpp LIBS juggler_app_core)
juggler_add_gtest(replay_test SOURCES replay_test.cpp LIBS juggler_app)
