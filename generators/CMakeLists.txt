# Programs that make data: the robot-log simulator (the dataset builder and the model-header
# exporter join it).
find_package(Threads REQUIRED)
add_executable(cacc-simulate cacc-simulate.cpp)
target_link_libraries(cacc-simulate PRIVATE cacc::sim cacc::image cacc_build_flags CLI11::CLI11)
target_include_directories(cacc-simulate PRIVATE ${PROJECT_SOURCE_DIR}/apps) # common/flags.hpp
install(TARGETS cacc-simulate)

add_executable(cacc-dataset cacc-dataset.cpp)
target_link_libraries(cacc-dataset PRIVATE cacc::cacc cacc_build_flags CLI11::CLI11 Threads::Threads)
target_include_directories(cacc-dataset PRIVATE ${PROJECT_SOURCE_DIR}/apps) # common/log_options.hpp
install(TARGETS cacc-dataset)
