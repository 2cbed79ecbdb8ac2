# tests for rt_core
