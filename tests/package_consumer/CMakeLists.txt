# A robot project using the installed package: find_package(cacc), link cacc::core only.
cmake_minimum_required(VERSION 3.20)
project(cacc_consumer LANGUAGES C CXX)
find_package(cacc REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE cacc::core)
# Debian keeps hdf5.h off the default include path: seeing it would mean cacc::core leaked HDF5.
target_compile_definitions(consumer PRIVATE CACC_CONSUMER_EXPECT_NO_HDF5)
