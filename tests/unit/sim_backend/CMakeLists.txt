# tests for sim_backend
