find_package(benchmark REQUIRED)

# One executable, one translation unit per area so each compiles on its own core.
add_executable(cacc-bench cacc_bench.cpp bench_dsp.cpp bench_train.cpp bench_realtime.cpp)
target_link_libraries(cacc-bench PRIVATE cacc::core cacc::dsp cacc::train cacc_build_flags benchmark::benchmark)

# A smoke run in CTest, so a bench that crashes fails CI; the figures come from running it alone.
if(CACC_BUILD_TESTS)
  add_test(NAME bench_smoke COMMAND cacc-bench --benchmark_filter=Batch1|Spectrogram|StreamTick
                                                --benchmark_min_time=0.01)
  # A filter that matches nothing (a typo) ran no benchmark and exited 0.
  add_test(NAME bench_filter_matching_nothing_fails
           COMMAND cacc-bench --benchmark_filter=NoSuchBenchmark)
  set_tests_properties(bench_filter_matching_nothing_fails PROPERTIES WILL_FAIL TRUE)
endif()
