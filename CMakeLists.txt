cmake_minimum_required(VERSION 3.25)
project(gradeflow VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(GRADEFLOW_WERROR "Treat warnings as errors" OFF)
set(GRADEFLOW_SANITIZE "" CACHE STRING "Sanitizers, e.g. address;undefined")
option(GRADEFLOW_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(GRADEFLOW_BENCH "Build benchmarks (Google Benchmark)" ON)
option(GRADEFLOW_TESTS "Build tests (GoogleTest)" ON)
# The ThreadSanitizer run (scripts/test.sh): only the tests of the parts with threads of their
# own (host, web, store, recovery, the live core) are defined, and built with their libraries.
option(GRADEFLOW_THREAD_TESTS_ONLY "Define only the tests of the threaded parts" OFF)
# The Debian packages' static archives of SUNDIALS, SQLite, libsodium and OpenSSL instead of their
# shared libraries: a `gradeflow` process starts about 1 ms sooner, in 3 ms (docs/benchmarks.md
# "Process start-up"), which counts where a library build runs `gradeflow optimize` hundreds of
# times. A security update of those packages then needs a rebuild; OFF links them dynamically.
option(GRADEFLOW_STATIC_DEPS "Link SUNDIALS, SQLite, libsodium and OpenSSL statically" ON)
set(OPENSSL_USE_STATIC_LIBS ${GRADEFLOW_STATIC_DEPS})  # FindOpenSSL, in every directory

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

include(cmake/GradeflowTarget.cmake)

find_package(tinyxml2 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

add_subdirectory(base)
add_subdirectory(charts)
add_subdirectory(tags)
add_subdirectory(plants)
add_subdirectory(optimizer)
add_subdirectory(mpc)
add_subdirectory(library)
add_subdirectory(engine)
add_subdirectory(live)
add_subdirectory(io)
add_subdirectory(store)
add_subdirectory(host)
add_subdirectory(web)
add_subdirectory(cli)

if(GRADEFLOW_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(bench)  # the chart generator is used by tests too; benchmarks when GRADEFLOW_BENCH
