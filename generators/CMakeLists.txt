# Programs that make data: the robot-log simulator (the dataset builder and the model-header
# exporter join it). They use the library alone (their flags: cacc::cli), nothing of apps/.
find_package(Threads REQUIRED)
add_executable(cacc-simulate cacc-simulate.cpp)
target_link_libraries(cacc-simulate PRIVATE cacc::sim cacc::image cacc::cli cacc_build_flags)
install(TARGETS cacc-simulate)

add_executable(cacc-dataset cacc-dataset.cpp)
target_link_libraries(cacc-dataset PRIVATE cacc::cacc cacc::cli cacc_build_flags Threads::Threads)
install(TARGETS cacc-dataset)
