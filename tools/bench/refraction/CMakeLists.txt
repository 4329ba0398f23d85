# Speed of the ray models (issue 7): added by host/adjust/refraction/CMakeLists.txt.
add_executable(bench_refraction bench_refraction.cc)
target_link_libraries(bench_refraction PRIVATE cib_refraction)

# Okamoto's simulated test (Tables 2-7) adjusted with the ray models: check-point RMS per depth.
add_executable(okamoto_check okamoto_check.cc)
target_link_libraries(okamoto_check PRIVATE cib_refraction)
