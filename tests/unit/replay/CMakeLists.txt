# tests for the replay page (replay/)
juggler_add_gtest(replay_test SOURCES replay_test.cpp LIBS juggler_app)
