# The simulated gantry behind real protocols: drive emulators (libmodbus servers), a GRBL and a light
# controller on pseudo-terminals, and a GigE Vision camera (Aravis's fake camera fed the simulated
# images), all over the simulated devices of sim/. Vendor headers only in the .cpp files. The peers
# encode every word, code and unit on the wire themselves, from the devices' documents; of the drivers
# they use only the config readers (what to serve where), so a misreading shared with a driver cannot
# pass a loopback test (tests/layers.sh checks it).
find_package(PkgConfig REQUIRED)
pkg_check_modules(PEER_MODBUS REQUIRED IMPORTED_TARGET libmodbus)
pkg_check_modules(PEER_ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)

add_library(gantry_sim_peers STATIC
  src/modbus_server.cpp
  src/az_drive.cpp
  src/cia402_drive.cpp
  src/pty_pair.cpp
  src/grbl_peer.cpp
  src/light_peer.cpp
  src/gige_camera_peer.cpp
  src/peer_set.cpp
)
target_include_directories(gantry_sim_peers PUBLIC include)
target_link_libraries(gantry_sim_peers PUBLIC gantry_sim PRIVATE gantry_driver_config PkgConfig::PEER_MODBUS PkgConfig::PEER_ARAVIS)

# gantry-peer: one emulated drive in a process of its own (tests kill it mid-move).
add_executable(gantry-peer tools/gantry_peer.cpp)
target_link_libraries(gantry-peer PRIVATE gantry_sim_peers CLI11::CLI11)
