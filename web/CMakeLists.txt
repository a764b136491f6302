# The web server: REST API under /api/v1, WebSocket push and static files, Boost.Beast on one
# port (docs/api.md). Beast is confined to server.cc.
find_package(Boost 1.74 REQUIRED)
find_package(OpenSSL REQUIRED)  # TLS (HTTPS, WSS), inside server.cc
add_library(gradeflow_web api.cc api_routes.cc auth.cc http_util.cc openapi.cc routes.cc static_files.cc server.cc
  views_json.cc modbus_gateway.cc)
target_include_directories(gradeflow_web PUBLIC ${PROJECT_SOURCE_DIR})
find_package(PkgConfig REQUIRED)
pkg_check_modules(MODBUS_WEB REQUIRED IMPORTED_TARGET libmodbus)  # the SCADA gateway's exception codes
target_link_libraries(gradeflow_web PUBLIC gradeflow_host gradeflow_store gradeflow_io PRIVATE PkgConfig::MODBUS_WEB Boost::boost OpenSSL::SSL OpenSSL::Crypto)
target_sources(gradeflow_web PRIVATE records_api.cc)  # the records routes (web/records_api.h)
gradeflow_target(gradeflow_web)
