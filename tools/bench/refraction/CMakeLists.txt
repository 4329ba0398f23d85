# Speed of the ray models (issue 7): added by host/adjust/refraction/CMakeLists.txt.
add_executable(bench_refraction bench_refraction.cc)
target_link_libraries(bench_refraction PRIVATE cib_refraction)
