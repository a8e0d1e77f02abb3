# A robot project using the installed package for its control loop: find_package(cacc COMPONENTS
# core dsp) and nothing else. run.sh configures it with every other dependency disabled, so this
# checks that those two components need only xsimd and the FFT.
cmake_minimum_required(VERSION 3.20)
project(cacc_consumer LANGUAGES C CXX)
find_package(cacc REQUIRED COMPONENTS core dsp)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE cacc::core cacc::dsp cacc::native)
# Debian keeps hdf5.h off the default include path: seeing it would mean cacc::core leaked HDF5.
target_compile_definitions(consumer PRIVATE CACC_CONSUMER_EXPECT_NO_HDF5)
