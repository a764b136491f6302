# libFuzzer targets, built only with -DGRADEFLOW_FUZZ=ON and clang. For coverage-guided fuzzing
# the libraries must be instrumented too, so configure a separate build directory with:
#
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DGRADEFLOW_FUZZ=ON \
#     -DGRADEFLOW_BENCH=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
#     -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer"
#   ninja -C build-fuzz fuzz_loader fuzz_expression fuzz_request fuzz_ws
#   tests/fuzz/run_fuzzers.sh build-fuzz 60
#
# (see tests/fuzz/run_fuzzers.sh). scripts/test.sh builds them in its sanitizer build instead
# (build-asan: clang, -fsanitize=fuzzer-no-link with GRADEFLOW_SANITIZE=address;undefined),
# where the tests run too.

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "GRADEFLOW_FUZZ=ON needs clang (CC=clang CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
endif()
if(NOT CMAKE_CXX_FLAGS MATCHES "fuzzer-no-link")
  message(WARNING "GRADEFLOW_FUZZ: CMAKE_CXX_FLAGS has no -fsanitize=fuzzer-no-link,address,undefined;"
                  " the libraries are not instrumented and the fuzzers see no coverage in them")
endif()

set(GRADEFLOW_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)

function(gradeflow_fuzzer name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_compile_options(${name} PRIVATE ${GRADEFLOW_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${GRADEFLOW_FUZZ_FLAGS})
  gradeflow_target(${name})
endfunction()

gradeflow_fuzzer(fuzz_loader gradeflow_charts)
gradeflow_fuzzer(fuzz_expression gradeflow_charts)

# The server (tests/fuzz/server_harness.h): the whole request path, and WebSocket frames.
gradeflow_fuzzer(fuzz_request gradeflow_web)
gradeflow_fuzzer(fuzz_ws gradeflow_web)
foreach(t fuzz_request fuzz_ws)
  target_compile_definitions(${t} PRIVATE GRADEFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

# The Modbus TCP server (io/modbus_server.h): raw bytes on a connection.
gradeflow_fuzzer(fuzz_modbus gradeflow_io)
