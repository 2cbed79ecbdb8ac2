# Closed-loop tests: the real plant (each engine) and the real core, 60 s of simulated time each.
add_executable(closed_loop_test closed_loop_test.cpp)
target_link_libraries(closed_loop_test PRIVATE juggler_app GTest::gtest GTest::gtest_main juggler_warnings)
target_compile_definitions(closed_loop_test PRIVATE JUGGLER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(closed_loop_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration TIMEOUT 900)

# juggler_script_test(NAME SCRIPT PROGRAM WORK TIMEOUT SECONDS [ARGS ...] [PROPERTIES ...]): the
# test NAME runs `bash SCRIPT PROGRAM SOURCE_DIR <this build folder>/WORK ARGS...`, label
# integration, with TIMEOUT and any further test PROPERTIES.
function(juggler_script_test name script program work)
  cmake_parse_arguments(PARSE_ARGV 4 arg "" "TIMEOUT" "ARGS;PROPERTIES")
  add_test(NAME ${name}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script} ${program} ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/${work} ${arg_ARGS})
  set_tests_properties(${name} PROPERTIES LABELS integration TIMEOUT ${arg_TIMEOUT}
                       ${arg_PROPERTIES})
endfunction()

# The binary as a user runs it.
juggler_script_test(JugglerCli.SummaryLogPlotAndExitStatuses cli_test.sh $<TARGET_FILE:juggler>
  cli_work TIMEOUT 300)

# `juggler-emulator` as a user runs it: --check-config, its start-up line, its text summary.
if(TARGET juggler-emulator)
  juggler_script_test(EmulatorCli.CheckConfigStartLineAndSummary emulator_cli_test.sh
    $<TARGET_FILE:juggler-emulator> emulator_cli_work TIMEOUT 120)
endif()

# Data files beside the installed binary, in $JUGGLER_DATA_DIR or --data-dir; never the source tree.
juggler_script_test(JugglerDataDir.InstalledBinaryEnvironmentAndOption data_dir_test.sh
  ${CMAKE_BINARY_DIR} data_dir_work TIMEOUT 120)

# What counts as juggling: the tennis-ball carry and the chatter corner end the run (exit 1); on
# each engine, with the same bounds.
juggler_script_test(JugglerCli.CarryAndDribbleAreNotJuggling verdict_test.sh $<TARGET_FILE:juggler>
  verdict_work ARGS simbody TIMEOUT 300)
juggler_script_test(JugglerCli.CarryAndDribbleAreNotJugglingMujoco verdict_test.sh
  $<TARGET_FILE:juggler> verdict_work_mujoco ARGS mujoco TIMEOUT 300)

# `juggler campaign` locally: table, replay by seed, shards merged byte-identically.
juggler_script_test(JugglerCampaign.TableReplayAndShardMerge campaign_test.sh $<TARGET_FILE:juggler>
  campaign_work TIMEOUT 300)

# A one-node Slurm runs a 20-episode campaign as an array job; merged, it equals the local run.
# Needs root (CI runs as root): skipped with exit 77 otherwise.
juggler_script_test(JugglerCampaign.SlurmArrayJobEqualsLocalRun slurm_campaign_test.sh
  $<TARGET_FILE:juggler> slurm_work TIMEOUT 400 PROPERTIES RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
# The 3D replay page in headless Chromium with its networking blocked (a 6 s run; about 30 s).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME JugglerReplay.PageDrawsTheTelemetryOffline
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/replay_test.py $<TARGET_FILE:juggler>
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/replay_work)
set_tests_properties(JugglerReplay.PageDrawsTheTelemetryOffline PROPERTIES
  LABELS integration RUN_SERIAL TRUE TIMEOUT 300)

# `juggler tune` end to end (tiny: 2 s episodes, one generation) and its bad-input errors; ~20 s.
juggler_script_test(JugglerTune.FragmentTablesDeterminismAndBadInput tune_test.sh
  $<TARGET_FILE:juggler> tune_work TIMEOUT 300)

# The paper reproduced (issue 7, acceptance 7): paper-drake.yaml against our plant, three starts.
juggler_script_test(JugglerPaperDrake.DrakeConditionsDropSoonerThanOurPlant paper_drake_test.sh
  $<TARGET_FILE:juggler> paper_drake_work TIMEOUT 300)

# Campaigns and tunes survive Ctrl-C (issue 15, item 6): interrupted, kept, resumed to the bytes of
# an uninterrupted run; --resume of another run refused. About 15 s and 40 s on two cores.
juggler_script_test(JugglerCampaign.InterruptedAndResumedEqualsUninterrupted campaign_resume_test.sh
  $<TARGET_FILE:juggler> campaign_resume_work TIMEOUT 300)
juggler_script_test(JugglerTune.InterruptedAndResumedEqualsUninterrupted tune_resume_test.sh
  $<TARGET_FILE:juggler> tune_resume_work TIMEOUT 300)

# `juggler-latency` (issue 18, item 4): a 2 s run, its histogram, JSON and summary line, and its
# bad arguments (exit 64). Real time (SCHED_FIFO when allowed), so alone; no performance bounds.
if(TARGET juggler-latency)
  add_test(NAME JugglerLatency.HistogramJsonAndBadArguments
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/latency_test.sh $<TARGET_FILE:juggler-latency>
            ${CMAKE_CURRENT_BINARY_DIR}/latency_work)
  set_tests_properties(JugglerLatency.HistogramJsonAndBadArguments PROPERTIES
    LABELS integration RUN_SERIAL TRUE TIMEOUT 60)
endif()
