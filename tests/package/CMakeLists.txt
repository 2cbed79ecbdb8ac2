# The Debian package built, installed into a clean Debian 12 root and run there (deb_test.sh;
# issue 18, acceptance 5). Needs root and the Debian archive: skipped (77) without root. Label
# `package`: run by scripts/test.sh in the release preset only (the package is the release build).
add_test(NAME package.deb_installs_and_runs_in_clean_bookworm
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deb_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/deb_work)
set_tests_properties(package.deb_installs_and_runs_in_clean_bookworm PROPERTIES
  LABELS package TIMEOUT 900 SKIP_RETURN_CODE 77)
