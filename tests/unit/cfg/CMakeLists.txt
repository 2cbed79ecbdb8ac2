# tests for cfg
# The sim section is read with sim_backend's reader, juggler_sim_config, which links no physics
# engine; CfgTests.DoNotLinkSimbody checks the test binary's NEEDED entries (objdump, so the
# cross build's too): neither Simbody nor MuJoCo.
juggler_add_gtest(juggler_cfg_tests SOURCES config_test.cpp malformed_test.cpp
  LIBS juggler_cfg juggler_sim_config)
add_test(NAME CfgTests.DoNotLinkSimbody
  COMMAND bash -c "! \"$1\" -p \"$2\" | grep NEEDED | grep -i -e simtk -e mujoco && \"$1\" -p \"$2\" | grep NEEDED | grep -q libyaml-cpp" _
          ${CMAKE_OBJDUMP} $<TARGET_FILE:juggler_cfg_tests>)
set_tests_properties(CfgTests.DoNotLinkSimbody PROPERTIES LABELS unit)

# The real binary on every malformed fixture: exit status 64 (EX_USAGE), one line on stderr.
if(TARGET juggler)
  file(GLOB JUGGLER_CFG_MALFORMED CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/malformed/*.yaml)
  foreach(fixture IN LISTS JUGGLER_CFG_MALFORMED)
    get_filename_component(name ${fixture} NAME_WE)
    add_test(NAME CfgCheckConfigExit.${name}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_config_exit.sh $<TARGET_FILE:juggler> ${fixture})
    set_tests_properties(CfgCheckConfigExit.${name} PROPERTIES LABELS unit)
  endforeach()
endif()
