# Real hardware backends behind the hardware interfaces (hw/): Modbus drives (libmodbus), serial
# controllers (libserialport, and termios for pseudo-terminals), GigE Vision cameras (Aravis).
# Vendor headers appear only in the .cpp files here; the drivers link hw/ and the vendor libraries
# only (no planner, OpenMP, libpng or JSON library: their options come parsed, drivers/config/).
find_package(PkgConfig REQUIRED)
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus)
pkg_check_modules(SERIALPORT REQUIRED IMPORTED_TARGET libserialport)
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)

# The protocol parsers, vendor-free: all that the fuzz build (scripts/fuzz) compiles of the drivers.
set(driver_parser_sources
  src/modbus/register_map.cpp
  src/grbl/grbl_protocol.cpp
  src/aravis/pixel_unpack.cpp
)
set(driver_device_sources
  src/registers.cpp
  src/modbus/modbus_link.cpp
  src/modbus/register_io.cpp
  src/modbus/direct_data_protocol.cpp
  src/modbus/cia402_protocol.cpp
  src/modbus/modbus_axis.cpp
  src/serial/serial_link.cpp
  src/serial/termios_link.cpp
  src/serial/libserialport_link.cpp
  src/grbl/grbl_controller.cpp
  src/grbl/grbl_axis.cpp
  src/light/serial_light.cpp
  src/aravis/aravis_camera.cpp
)
if(GANTRY_FUZZ)
  add_library(gantry_drivers STATIC ${driver_parser_sources})
else()
  add_library(gantry_drivers STATIC ${driver_parser_sources} ${driver_device_sources})
  target_link_libraries(gantry_drivers PRIVATE PkgConfig::MODBUS PkgConfig::SERIALPORT PkgConfig::ARAVIS)
endif()
target_include_directories(gantry_drivers PUBLIC include)
target_link_libraries(gantry_drivers PUBLIC gantry_hw)

# The drivers' JSON side: register-map files and backend parameters read with ConfigNode (errors name
# file, pointer, value and bound). Used by the daemon's backend table and by the simulated peers.
add_library(gantry_driver_config STATIC
  config/src/modbus_config.cpp
  config/src/serial_config.cpp
  config/src/light_config.cpp
  config/src/aravis_config.cpp
)
target_include_directories(gantry_driver_config PUBLIC config/include)
target_link_libraries(gantry_driver_config PUBLIC gantry_drivers gantry_base)
