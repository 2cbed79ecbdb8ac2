# tests for rt_core
juggler_add_gtest(estimator_test SOURCES estimator_test.cpp LIBS juggler_core)
juggler_add_gtest(estimator_truth_test SOURCES estimator_truth_test.cpp LIBS juggler_core)
juggler_add_gtest(learners_test SOURCES learners_test.cpp LIBS juggler_core)
if(TARGET juggler_sim)  # against the plant: not in the cross build
  juggler_add_gtest(estimator_plant_test SOURCES estimator_plant_test.cpp LIBS juggler_core juggler_sim juggler_cfg)
endif()
juggler_add_gtest(law_test SOURCES law_test.cpp LIBS juggler_core)
juggler_add_gtest(ik_test SOURCES ik_test.cpp LIBS juggler_core juggler_cfg)
juggler_add_gtest(supervisor_test SOURCES supervisor_test.cpp LIBS juggler_core)
juggler_add_gtest(allocation_test SOURCES allocation_test.cpp LIBS juggler_core juggler_cfg)
juggler_add_gtest(executive_test SOURCES executive_test.cpp LIBS juggler_core juggler_cfg)
juggler_add_gtest(command_limits_test SOURCES command_limits_test.cpp LIBS juggler_core juggler_cfg)
# Minutes under qemu-aarch64 (long simulated flights; 100,000 random cycles): not in its run.
juggler_label_gtest(estimator_truth_test qemu_slow)
juggler_label_gtest(command_limits_test qemu_slow)
juggler_add_gtest(reach_test SOURCES reach_test.cpp LIBS juggler_core juggler_cfg)
