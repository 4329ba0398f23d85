# cib_plot: the files PLplot writes (sizes, text, colours), the refusals, and concurrent writers.
if(TARGET cib_plot)
  add_executable(plot_test plot_test.cc)
  target_link_libraries(plot_test PRIVATE cib_plot GTest::gtest_main)
  gtest_discover_tests(plot_test)
endif()
