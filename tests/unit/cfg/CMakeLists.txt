# tests for cfg
