# Benchmarks and tools built with the tree (not tests: they measure, docs/benchmarks.md reports).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/proto/bench_link.cc)
  add_executable(bench_link bench/proto/bench_link.cc)
  target_link_libraries(bench_link PRIVATE cib_frame cib_proto_c)
endif()
