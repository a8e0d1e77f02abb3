# A robot-side program: the installed cacc package, one exported model header, a 1 kHz loop.
#   cacc-export --model M.h5 --out model.hpp
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<cacc prefix> -DCACC_MODEL_HEADER=$PWD/model.hpp
cmake_minimum_required(VERSION 3.20)
project(cacc_control_loop LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CACC_MODEL_HEADER "" CACHE FILEPATH "a header written by cacc-export")
if(NOT EXISTS "${CACC_MODEL_HEADER}")
  message(FATAL_ERROR "set CACC_MODEL_HEADER to a header written by cacc-export")
endif()
find_package(cacc REQUIRED)
add_executable(control_loop main.cpp)
# The engine and the spectrogram path only: no HDF5, no OpenCV, no file I/O at run time.
target_link_libraries(control_loop PRIVATE cacc::core cacc::dsp)
target_compile_definitions(control_loop PRIVATE CACC_MODEL_HEADER="${CACC_MODEL_HEADER}")
target_compile_options(control_loop PRIVATE -march=native)
