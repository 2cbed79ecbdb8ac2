# tests for the episode library (episodes/)
juggler_add_gtest(juggler_app_verdict_tests SOURCES verdict_campaign_test.cpp LIBS juggler_app_core)
