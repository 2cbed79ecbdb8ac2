# tests for drivers/hil: the hil/lab section reader through the config loader (no sockets).
juggler_add_gtest(hil_config_test SOURCES hil_config_test.cpp LIBS juggler_hil_config juggler_sim_config)
