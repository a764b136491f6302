# The web server: REST API under /api/v1, WebSocket push and static files, Boost.Beast on one
# port (docs/api.md). Beast is confined to server.cc.
find_package(Boost 1.74 REQUIRED)
add_library(gradeflow_web api.cc openapi.cc static_files.cc server.cc)
target_include_directories(gradeflow_web PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gradeflow_web PUBLIC gradeflow_host PRIVATE Boost::boost)
gradeflow_target(gradeflow_web)
