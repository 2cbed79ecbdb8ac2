# Drivers: the FRI arm, the DDS and CAN ball sources, and hil/ (the hil and lab deployments'
# factory, which needs the other three and the cfg tree reader). `juggler` links all of them.
add_subdirectory(fri)
add_subdirectory(dds)
add_subdirectory(can)
add_subdirectory(hil)
