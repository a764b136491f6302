# Field I/O over Modbus TCP (io/, docs/io.md): the map between tags and a device's registers,
# the client (gradeflow's tags against a PLC: io/modbus_client.h) and the server (tags exposed
# as a device: io/modbus_server.h), on libmodbus.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus)
find_package(Threads REQUIRED)
add_library(gradeflow_io modbus_map.cc modbus_client.cc modbus_server.cc)
target_include_directories(gradeflow_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gradeflow_io PUBLIC gradeflow_tags gradeflow_live gradeflow_base nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::MODBUS Threads::Threads)
gradeflow_target(gradeflow_io)
