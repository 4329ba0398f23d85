# libFuzzer harness for the scene, session and station documents (preset asan: clang, ASan, UBSan).
# A bounded run is part of the suite; the long run is in docs/benchmarks.md. The corpus is seeded
# from the repo's own files: the scenes of tools/scenes, the station.toml of docs/station.md and
# tests/fuzz/seeds; libFuzzer writes the inputs it finds into the build folder's corpus only.
add_executable(fuzz_documents fuzz_documents.cc)
target_link_libraries(fuzz_documents PRIVATE cib_render cib_measure cib_station_config cib_common)
target_compile_options(fuzz_documents PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_documents PRIVATE -fsanitize=fuzzer)
foreach(lib cib_common cib_render cib_measure cib_station_config)
  cib_sanitize(${lib})  # coverage instrumentation for the fuzzer
endforeach()

set(corpus ${CMAKE_CURRENT_BINARY_DIR}/fuzz_documents_corpus)
file(MAKE_DIRECTORY ${corpus})
file(GLOB scenes ${PROJECT_SOURCE_DIR}/tools/scenes/*.json)
file(COPY ${scenes} DESTINATION ${corpus})
file(READ ${PROJECT_SOURCE_DIR}/docs/station.md station_md)
string(REGEX MATCH "```toml\n[^`]*```" station_toml "${station_md}")
string(REGEX REPLACE "^```toml\n" "" station_toml "${station_toml}")
string(REGEX REPLACE "```$" "" station_toml "${station_toml}")
file(WRITE ${corpus}/station.toml "${station_toml}")
add_test(NAME fuzz_documents_60s
         COMMAND fuzz_documents -max_total_time=60 -max_len=16384 -timeout=10 -print_final_stats=1
                 ${corpus} ${CMAKE_CURRENT_SOURCE_DIR}/seeds)
set_tests_properties(fuzz_documents_60s PROPERTIES TIMEOUT 300)
