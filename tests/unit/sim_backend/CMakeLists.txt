# tests for sim_backend
juggler_add_gtest(juggler_sim_backend_tests
  SOURCES
    kinematics_test.cpp
    contact_test.cpp
    plant_test.cpp
    camera_test.cpp
    sim_arm_test.cpp
  LIBS juggler_sim juggler_core juggler_cfg)
