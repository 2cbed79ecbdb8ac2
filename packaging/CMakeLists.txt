# The deployment on the real-time PC (docs/rt-pc.md): the configs under /etc/juggler/ that the
# systemd unit's instances name, the unit juggler@.service, the docs, and the Debian package
# (`cmake --build --preset release --target package` -> build/release/juggler_VERSION_amd64.deb).
#
# Where the configs and the unit go depends on the prefix, which is known only at install time
# (`cmake --install --prefix P`, or CPack's /usr): install_deployment.cmake writes them then.
#   prefix /usr (the package):  /etc/juggler/NAME.yaml, /lib/systemd/system/juggler@.service
#   any other prefix P:         P/etc/juggler/NAME.yaml, P/lib/systemd/system/juggler@.service

# The configs a unit instance names: juggler@lab.service runs /etc/juggler/lab.yaml. Copies of
# cfg/NAME.yaml; a base among them stays relative (lab-can.yaml -> the edited /etc lab.yaml), any
# other base (sim.yaml) is named by its installed path in the data directory.
set(JUGGLER_ETC_CONFIGS lab.yaml lab-can.yaml hil-dds.yaml hil-vcan.yaml)
configure_file(install_deployment.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/install_deployment.cmake @ONLY)
install(SCRIPT ${CMAKE_CURRENT_BINARY_DIR}/install_deployment.cmake)

# The docs: /usr/share/doc/juggler/README.md and docs/ beside it, as in the source tree, so that
# the README's docs/... references hold (the unit's Documentation= names docs/rt-pc.md).
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION share/doc/juggler)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION share/doc/juggler/docs
  FILES_MATCHING PATTERN "*.md" PATTERN "*.png")

# The Debian package. Depends: the shared libraries' packages (dpkg-shlibdeps), and what it cannot
# see: gnuplot, run for DIR/juggle.png (app/telemetry_log.cpp), and libjs-three, whose three.min.js
# the replay page inlines (app/replay.cpp: /usr/share/javascript/three/three.min.js).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME juggler)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # juggler_VERSION_amd64.deb
set(CPACK_PACKAGE_CONTACT "juggler maintainers <juggler@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
  "real-time firmware that makes a KUKA LBR iiwa with a paddle juggle a ball")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION  # below CPACK_PACKAGE_DESCRIPTION_SUMMARY's line
  "juggler drives a simulation (Simbody, MuJoCo) or, over KUKA FRI 1.x-compatible UDP, the real\n\
arm or juggler-emulator, with the ball over Cyclone DDS or SocketCAN. The package ships the\n\
programs, the configs and robot models (/usr/share/juggler/), the lab and hil configs as\n\
conffiles (/etc/juggler/), the systemd unit juggler@.service (never enabled by the package)\n\
and the docs; /usr/share/doc/juggler/docs/rt-pc.md sets up the real-time PC.")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "gnuplot-nox | gnuplot, libjs-three")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "rt-tests, ethtool, linux-image-rt-amd64")
# The /etc configs are conffiles: an edited one survives an upgrade. No maintainer scripts: the
# package never enables or starts the unit.
set(conffiles "")
foreach(name IN LISTS JUGGLER_ETC_CONFIGS)
  string(APPEND conffiles "/etc/juggler/${name}\n")
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/debian/conffiles "${conffiles}")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${CMAKE_CURRENT_BINARY_DIR}/debian/conffiles)
include(CPack)
