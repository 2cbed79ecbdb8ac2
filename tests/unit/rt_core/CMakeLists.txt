# tests for rt_core
juggler_add_gtest(estimator_test SOURCES estimator_test.cpp LIBS juggler_core)
juggler_add_gtest(law_test SOURCES law_test.cpp LIBS juggler_core)
juggler_add_gtest(ik_test SOURCES ik_test.cpp LIBS juggler_core juggler_cfg)
juggler_add_gtest(supervisor_test SOURCES supervisor_test.cpp LIBS juggler_core)
juggler_add_gtest(allocation_test SOURCES allocation_test.cpp LIBS juggler_core juggler_cfg)
juggler_add_gtest(executive_test SOURCES executive_test.cpp LIBS juggler_core juggler_cfg)
juggler_add_gtest(command_limits_test SOURCES command_limits_test.cpp LIBS juggler_core juggler_cfg)
