# tests for sim_backend
juggler_add_gtest(juggler_sim_backend_tests
  SOURCES
    kinematics_test.cpp
    contact_test.cpp
    plant_test.cpp
    camera_test.cpp
    sim_arm_test.cpp
    deployment_test.cpp
  LIBS juggler_sim juggler_core juggler_cfg)

# `juggler --check-config` on a model MuJoCo rejects: exit 64, one line naming the key.
if(TARGET juggler)
  add_test(NAME CfgCheckConfigExit.mujoco_rejects_model
    COMMAND bash ${PROJECT_SOURCE_DIR}/tests/unit/cfg/check_config_exit.sh $<TARGET_FILE:juggler>
            ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/mujoco_rejects_model.yaml)
  set_tests_properties(CfgCheckConfigExit.mujoco_rejects_model PROPERTIES LABELS unit)
endif()

# The emulator's plant too: `juggler-emulator --check-config` with sim.engine mujoco and the same
# model file exits 64 with one line naming the key.
if(TARGET juggler-emulator)
  add_test(NAME EmulatorCheckConfig.MujocoRejectsTheModelNamingTheKey
    COMMAND bash -c "out=$(\"$1\" --config \"$2\" --check-config --set robot.model=\"$3\" --set sim.engine=mujoco 2>&1 >/dev/null); st=$?; echo \"$out\"; [ $st -eq 64 ] && [ $(printf '%s\\n' \"$out\" | wc -l) -eq 1 ] && case \"$out\" in *'robot.model (joint A4 and its link): MuJoCo rejects'*) true ;; *) false ;; esac" _
            $<TARGET_FILE:juggler-emulator> ${PROJECT_SOURCE_DIR}/cfg/emulator.yaml
            ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/massless_link.yaml)
  set_tests_properties(EmulatorCheckConfig.MujocoRejectsTheModelNamingTheKey PROPERTIES LABELS unit)
endif()
