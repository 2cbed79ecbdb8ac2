# Closed-loop tests: the real plant (each engine) and the real core, 60 s of simulated time each.
add_executable(closed_loop_test closed_loop_test.cpp)
target_link_libraries(closed_loop_test PRIVATE juggler_app GTest::gtest GTest::gtest_main juggler_warnings)
target_compile_definitions(closed_loop_test PRIVATE JUGGLER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(closed_loop_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration TIMEOUT 900)

# The binary as a user runs it.
add_test(NAME JugglerCli.SummaryLogPlotAndExitStatuses
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:juggler> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/cli_work)
set_tests_properties(JugglerCli.SummaryLogPlotAndExitStatuses PROPERTIES LABELS integration TIMEOUT 300)

# `juggler-emulator` as a user runs it: --check-config, its start-up line, its text summary.
if(TARGET juggler-emulator)
  add_test(NAME EmulatorCli.CheckConfigStartLineAndSummary
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/emulator_cli_test.sh $<TARGET_FILE:juggler-emulator>
            ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/emulator_cli_work)
  set_tests_properties(EmulatorCli.CheckConfigStartLineAndSummary PROPERTIES LABELS integration TIMEOUT 120)
endif()

# Data files beside the installed binary, in $JUGGLER_DATA_DIR or --data-dir; never the source tree.
add_test(NAME JugglerDataDir.InstalledBinaryEnvironmentAndOption
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/data_dir_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/data_dir_work)
set_tests_properties(JugglerDataDir.InstalledBinaryEnvironmentAndOption PROPERTIES LABELS integration TIMEOUT 120)

# What counts as juggling: the tennis-ball carry and the chatter corner end the run (exit 1); on
# each engine, with the same bounds.
add_test(NAME JugglerCli.CarryAndDribbleAreNotJuggling
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/verdict_test.sh $<TARGET_FILE:juggler> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/verdict_work simbody)
set_tests_properties(JugglerCli.CarryAndDribbleAreNotJuggling PROPERTIES LABELS integration TIMEOUT 300)
add_test(NAME JugglerCli.CarryAndDribbleAreNotJugglingMujoco
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/verdict_test.sh $<TARGET_FILE:juggler> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/verdict_work_mujoco mujoco)
set_tests_properties(JugglerCli.CarryAndDribbleAreNotJugglingMujoco PROPERTIES LABELS integration TIMEOUT 300)

# `juggler campaign` locally: table, replay by seed, shards merged byte-identically.
add_test(NAME JugglerCampaign.TableReplayAndShardMerge
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/campaign_test.sh $<TARGET_FILE:juggler> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/campaign_work)
set_tests_properties(JugglerCampaign.TableReplayAndShardMerge PROPERTIES LABELS integration TIMEOUT 300)

# A one-node Slurm runs a 20-episode campaign as an array job; merged, it equals the local run.
# Needs root (CI runs as root): skipped with exit 77 otherwise.
add_test(NAME JugglerCampaign.SlurmArrayJobEqualsLocalRun
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_campaign_test.sh $<TARGET_FILE:juggler> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/slurm_work)
set_tests_properties(JugglerCampaign.SlurmArrayJobEqualsLocalRun PROPERTIES
  LABELS integration RUN_SERIAL TRUE TIMEOUT 400 SKIP_RETURN_CODE 77)
# The 3D replay page in headless Chromium with its networking blocked (a 6 s run; about 30 s).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME JugglerReplay.PageDrawsTheTelemetryOffline
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/replay_test.py $<TARGET_FILE:juggler>
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/replay_work)
set_tests_properties(JugglerReplay.PageDrawsTheTelemetryOffline PROPERTIES
  LABELS integration RUN_SERIAL TRUE TIMEOUT 300)

# `juggler tune` end to end (tiny: 2 s episodes, one generation) and its bad-input errors; ~20 s.
add_test(NAME JugglerTune.FragmentTablesDeterminismAndBadInput
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tune_test.sh $<TARGET_FILE:juggler> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/tune_work)
set_tests_properties(JugglerTune.FragmentTablesDeterminismAndBadInput PROPERTIES LABELS integration TIMEOUT 300)

# The paper reproduced (issue 7, acceptance 7): paper-drake.yaml against our plant, three starts.
add_test(NAME JugglerPaperDrake.DrakeConditionsDropSoonerThanOurPlant
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/paper_drake_test.sh $<TARGET_FILE:juggler> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/paper_drake_work)
set_tests_properties(JugglerPaperDrake.DrakeConditionsDropSoonerThanOurPlant PROPERTIES LABELS integration TIMEOUT 300)

# Campaigns and tunes survive Ctrl-C (issue 15, item 6): interrupted, kept, resumed to the bytes of
# an uninterrupted run; --resume of another run refused. About 15 s and 40 s on two cores.
add_test(NAME JugglerCampaign.InterruptedAndResumedEqualsUninterrupted
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/campaign_resume_test.sh $<TARGET_FILE:juggler> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/campaign_resume_work)
set_tests_properties(JugglerCampaign.InterruptedAndResumedEqualsUninterrupted PROPERTIES LABELS integration TIMEOUT 300)
add_test(NAME JugglerTune.InterruptedAndResumedEqualsUninterrupted
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tune_resume_test.sh $<TARGET_FILE:juggler> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/tune_resume_work)
set_tests_properties(JugglerTune.InterruptedAndResumedEqualsUninterrupted PROPERTIES LABELS integration TIMEOUT 300)

# `juggler-latency` (issue 18, item 4): a 2 s run, its histogram, JSON and summary line, and its
# bad arguments (exit 64). Real time (SCHED_FIFO when allowed), so alone; no performance bounds.
if(TARGET juggler-latency)
  add_test(NAME JugglerLatency.HistogramJsonAndBadArguments
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/latency_test.sh $<TARGET_FILE:juggler-latency>
            ${CMAKE_CURRENT_BINARY_DIR}/latency_work)
  set_tests_properties(JugglerLatency.HistogramJsonAndBadArguments PROPERTIES
    LABELS integration RUN_SERIAL TRUE TIMEOUT 60)
endif()
