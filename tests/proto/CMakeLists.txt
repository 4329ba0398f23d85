# Tests of the protocol: framing library, C <-> C++ encodings, the code list.
add_executable(frame_test frame_test.cc)
target_link_libraries(frame_test PRIVATE cib_frame GTest::gtest_main)
cib_sanitize(frame_test)
gtest_discover_tests(frame_test)

add_executable(link_stack_test link_stack_test.cc)
target_link_libraries(link_stack_test PRIVATE cib_frame GTest::gtest_main)
cib_sanitize(link_stack_test)
gtest_discover_tests(link_stack_test)

add_executable(roundtrip_test roundtrip_test.cc)
target_link_libraries(roundtrip_test PRIVATE cib_proto_c cib_proto_cpp cib_frame GTest::gtest_main)
cib_sanitize(roundtrip_test)
gtest_discover_tests(roundtrip_test)

add_executable(codes_test codes_test.cc)
target_link_libraries(codes_test PRIVATE cib_codes GTest::gtest_main)
target_compile_definitions(codes_test PRIVATE
  CIB_CODES_CSV="${PROJECT_SOURCE_DIR}/docs/codes.csv"
  CIB_CODES_TOOL="$<TARGET_FILE:cib-codes>")
gtest_discover_tests(codes_test)

# libFuzzer harness for the frame decoder and message dispatch (preset "asan": clang, ASan, UBSan).
if(CIB_FUZZ)
  add_executable(fuzz_link fuzz_link.c)
  target_link_libraries(fuzz_link PRIVATE cib_frame cib_proto_c)
  target_compile_options(fuzz_link PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
  target_link_options(fuzz_link PRIVATE -fsanitize=fuzzer,address,undefined)
  # A short run is part of the suite; the long run is documented in docs/benchmarks.md.
  # libFuzzer writes new inputs into its corpus folder: keep it in the build folder.
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fuzz_corpus)
  add_test(NAME fuzz_link_60s COMMAND fuzz_link -max_total_time=60 -max_len=2048
           -print_final_stats=1 ${CMAKE_CURRENT_BINARY_DIR}/fuzz_corpus)
endif()
