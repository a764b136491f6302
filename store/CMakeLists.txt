# Durable records (docs/records.md): SQLite (WAL) audit trail with an HMAC chain, runs, events,
# trends, the recovery journal, approvals, users (Argon2id), sessions and API keys; the
# Recorder writes them on its own thread.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
find_package(Threads REQUIRED)
add_library(gradeflow_store store.cc users.cc recorder.cc utf8.cc)
target_include_directories(gradeflow_store PUBLIC ${PROJECT_SOURCE_DIR})
# gradeflow_sqlite3, gradeflow_sodium: the one copy of each in a process (the tests that open the
# database themselves link the same one: two SQLite copies in one process break its file locks).
add_library(gradeflow_sqlite3 INTERFACE)
add_library(gradeflow_sodium INTERFACE)
if(GRADEFLOW_STATIC_DEPS)
  find_library(GRADEFLOW_SQLITE3_ARCHIVE NAMES libsqlite3.a HINTS ${SQLITE3_LIBRARY_DIRS} REQUIRED)
  find_library(GRADEFLOW_SODIUM_ARCHIVE NAMES libsodium.a HINTS ${SODIUM_LIBRARY_DIRS} REQUIRED)
  target_include_directories(gradeflow_sqlite3 INTERFACE ${SQLITE3_INCLUDE_DIRS})
  target_link_libraries(gradeflow_sqlite3 INTERFACE ${GRADEFLOW_SQLITE3_ARCHIVE} m Threads::Threads ${CMAKE_DL_LIBS})
  target_include_directories(gradeflow_sodium INTERFACE ${SODIUM_INCLUDE_DIRS})
  target_link_libraries(gradeflow_sodium INTERFACE ${GRADEFLOW_SODIUM_ARCHIVE} Threads::Threads)
else()
  target_link_libraries(gradeflow_sqlite3 INTERFACE PkgConfig::SQLITE3)
  target_link_libraries(gradeflow_sodium INTERFACE PkgConfig::SODIUM)
endif()
target_link_libraries(gradeflow_store
  PUBLIC nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE gradeflow_base gradeflow_sqlite3 gradeflow_sodium)
gradeflow_target(gradeflow_store)
