# tests for rt_core
juggler_add_gtest(estimator_test SOURCES estimator_test.cpp LIBS juggler_core)
juggler_add_gtest(estimator_truth_test SOURCES estimator_truth_test.cpp LIBS juggler_core)
juggler_add_gtest(estimator_plant_test SOURCES estimator_plant_test.cpp LIBS juggler_core juggler_sim juggler_cfg)
juggler_add_gtest(law_test SOURCES law_test.cpp LIBS juggler_core)
juggler_add_gtest(ik_test SOURCES ik_test.cpp LIBS juggler_core juggler_cfg)
juggler_add_gtest(supervisor_test SOURCES supervisor_test.cpp LIBS juggler_core)
juggler_add_gtest(allocation_test SOURCES allocation_test.cpp LIBS juggler_core juggler_cfg)
juggler_add_gtest(executive_test SOURCES executive_test.cpp LIBS juggler_core juggler_cfg)
