# juggler-latency's window and figures (latency/wakeup.hpp); the program itself: tests/integration.
juggler_add_gtest(juggler_latency_tests SOURCES wakeup_window_test.cpp LIBS juggler_latency)
