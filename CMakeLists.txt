cmake_minimum_required(VERSION 3.21) # PROJECT_IS_TOP_LEVEL
# The version is written once, in include/cacc/core/version.hpp.
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/include/cacc/core/version.hpp _cacc_version
     REGEX "inline constexpr const char\\* version = ")
string(REGEX MATCH "[0-9]+\\.[0-9]+\\.[0-9]+" _cacc_version "${_cacc_version}")
project(cacc VERSION ${_cacc_version} LANGUAGES C CXX
        DESCRIPTION "Compile-time CNNs for collision-aware contact classification")

option(CACC_BUILD_APPS "Build the command-line apps" ON)
option(CACC_BUILD_GENERATORS "Build the data and code generators" ON)
# Tests and benchmarks only when cacc is the project being built, not when a user's project adds it
# with add_subdirectory or FetchContent.
option(CACC_BUILD_TESTS "Build the Boost.Test suites" ${PROJECT_IS_TOP_LEVEL})
option(CACC_BUILD_BENCH "Build cacc-bench (Google Benchmark)" ${PROJECT_IS_TOP_LEVEL})
option(CACC_SANITIZE "Build everything with -fsanitize=address,undefined" OFF)
option(CACC_BUILD_FUZZ "Build the libFuzzer targets (clang; docs/reliability.md)" OFF)
set(CACC_ARCH_FLAGS "-march=native" CACHE STRING "Target flags for apps, tests and bench")

if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# ---------------------------------------------------------------------------
# Header-only library, split so a control loop links only what it includes.
#   cacc::core  - tensors, layers, kernels, networks, models (std, xsimd, pthreads)
#   cacc::io    - model and tensor files, robot logs (HDF5)
#   cacc::dsp   - spectrograms and the window -> tensor path (FFTW)
#   cacc::image - PNG, OpenCV preprocessing and drawing (OpenCV, libpng, libdeflate)
#   cacc::sim   - the robot-log simulator (orocos-kdl)
#   cacc::train - training (Eigen; checkpoints in HDF5)
#   cacc::tune  - search spaces, Hyperband, Gaussian processes, the search (nlohmann-json, Eigen)
#   cacc::eval, cacc::realtime, cacc::data, cacc::baseline, cacc::plot, cacc::codegen - the rooms
#                 of the same names, on the targets above
#   cacc::cacc  - everything
# ---------------------------------------------------------------------------
# xsimd is header-only; Debian's CMake target drags in an xtl target it does not ship, so only
# its include directory is used.
find_path(CACC_XSIMD_INCLUDE_DIR xsimd/xsimd.hpp REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Threads REQUIRED) # core's WorkerPool (batch inference), train's ThreadPool

add_library(cacc_core INTERFACE)
add_library(cacc::core ALIAS cacc_core)
set_target_properties(cacc_core PROPERTIES EXPORT_NAME core)
target_compile_features(cacc_core INTERFACE cxx_std_20)
target_include_directories(cacc_core INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(cacc_core SYSTEM INTERFACE $<BUILD_INTERFACE:${CACC_XSIMD_INCLUDE_DIR}>)
target_link_libraries(cacc_core INTERFACE Threads::Threads)

add_library(cacc_io INTERFACE)
add_library(cacc::io ALIAS cacc_io)
set_target_properties(cacc_io PROPERTIES EXPORT_NAME io)
target_link_libraries(cacc_io INTERFACE cacc_core hdf5::hdf5)

# cacc::dsp - PSD, thesis images, window -> tensor (no OpenCV, usable in a control loop). Its FFT
# (dsp/fft.hpp) is FFTW's (GPL-2+) or KissFFT's header-only C++ template (BSD-3-Clause):
# -DCACC_FFT=kissfft gives a control loop without GPL code. KissFFT's header is used by the tests
# beside FFTW wherever it is installed.
set(CACC_FFT "fftw" CACHE STRING "FFT backend of cacc::dsp: fftw | kissfft")
set_property(CACHE CACC_FFT PROPERTY STRINGS fftw kissfft)
add_library(cacc_dsp INTERFACE)
add_library(cacc::dsp ALIAS cacc_dsp)
set_target_properties(cacc_dsp PROPERTIES EXPORT_NAME dsp)
target_link_libraries(cacc_dsp INTERFACE cacc_core)
find_path(CACC_KISSFFT_INCLUDE_DIR kissfft/kissfft.hh)
if(CACC_FFT STREQUAL "kissfft")
  if(NOT CACC_KISSFFT_INCLUDE_DIR)
    message(FATAL_ERROR "CACC_FFT=kissfft: kissfft/kissfft.hh not found (Debian: libkissfft-dev)")
  endif()
  target_compile_definitions(cacc_dsp INTERFACE CACC_FFT_KISSFFT)
  target_include_directories(cacc_dsp SYSTEM INTERFACE
                             $<BUILD_INTERFACE:${CACC_KISSFFT_INCLUDE_DIR}>)
elseif(CACC_FFT STREQUAL "fftw")
  find_path(CACC_FFTW_INCLUDE_DIR fftw3.h REQUIRED)
  find_library(CACC_FFTW_LIBRARY fftw3 REQUIRED)
  target_link_libraries(cacc_dsp INTERFACE $<BUILD_INTERFACE:${CACC_FFTW_LIBRARY}>)
  target_include_directories(cacc_dsp SYSTEM INTERFACE $<BUILD_INTERFACE:${CACC_FFTW_INCLUDE_DIR}>)
else()
  message(FATAL_ERROR "CACC_FFT=${CACC_FFT}: fftw or kissfft")
endif()

# cacc::image - PNG in/out (libdeflate or libpng reads PNGs: errors come back as text), OpenCV
# preprocessing, drawing
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(PNG REQUIRED)
# libdeflate inflates the plain RGB(A) PNGs cacc reads most (image/png_fast.hpp)
find_path(CACC_DEFLATE_INCLUDE_DIR libdeflate.h REQUIRED)
find_library(CACC_DEFLATE_LIBRARY deflate REQUIRED)
add_library(cacc_image INTERFACE)
add_library(cacc::image ALIAS cacc_image)
set_target_properties(cacc_image PROPERTIES EXPORT_NAME image)
target_link_libraries(cacc_image INTERFACE cacc_dsp opencv_core opencv_imgproc opencv_imgcodecs
                                            PNG::PNG $<BUILD_INTERFACE:${CACC_DEFLATE_LIBRARY}>)
target_include_directories(cacc_image SYSTEM INTERFACE $<BUILD_INTERFACE:${CACC_DEFLATE_INCLUDE_DIR}>)

# cacc::sim - the robot-log simulator (orocos-kdl, Eigen)
find_package(orocos_kdl REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
add_library(cacc_sim INTERFACE)
add_library(cacc::sim ALIAS cacc_sim)
set_target_properties(cacc_sim PROPERTIES EXPORT_NAME sim)
target_link_libraries(cacc_sim INTERFACE cacc_io Eigen3::Eigen ${orocos_kdl_LIBRARIES})

# cacc::train - backward passes, optimisers, the trainer (Eigen for the GEMMs)
add_library(cacc_train INTERFACE)
add_library(cacc::train ALIAS cacc_train)
set_target_properties(cacc_train PROPERTIES EXPORT_NAME train)
target_link_libraries(cacc_train INTERFACE cacc_core cacc_io Eigen3::Eigen)

# cacc::tune - search spaces, Hyperband's schedule, the Gaussian process, the search and its
# executor interface (nlohmann-json, Eigen; io for trials.jsonl's atomic writes and TensorBoard)
find_package(nlohmann_json 3 REQUIRED)
add_library(cacc_tune INTERFACE)
add_library(cacc::tune ALIAS cacc_tune)
set_target_properties(cacc_tune PROPERTIES EXPORT_NAME tune)
target_link_libraries(cacc_tune INTERFACE cacc_core cacc_io Eigen3::Eigen nlohmann_json::nlohmann_json)

# cacc::convert - foreign logs (CSV, MATLAB .mat through matio) to torque logs, resampled with
# libsoxr. Not part of cacc::cacc: only programs that read foreign logs need matio and soxr.
find_path(CACC_MATIO_INCLUDE_DIR matio.h REQUIRED)
find_library(CACC_MATIO_LIBRARY matio REQUIRED)
find_path(CACC_SOXR_INCLUDE_DIR soxr.h REQUIRED)
find_library(CACC_SOXR_LIBRARY soxr REQUIRED)
add_library(cacc_convert INTERFACE)
add_library(cacc::convert ALIAS cacc_convert)
set_target_properties(cacc_convert PROPERTIES EXPORT_NAME convert)
target_link_libraries(cacc_convert INTERFACE cacc_io
  $<BUILD_INTERFACE:${CACC_MATIO_LIBRARY}> $<BUILD_INTERFACE:${CACC_SOXR_LIBRARY}>)
target_include_directories(cacc_convert SYSTEM INTERFACE
  $<BUILD_INTERFACE:${CACC_MATIO_INCLUDE_DIR}> $<BUILD_INTERFACE:${CACC_SOXR_INCLUDE_DIR}>)

# The rooms above these have targets of their own too, each linking what its headers include
# (docs/architecture.md's rooms table): eval (std only), realtime (dsp, eval), data (io, dsp,
# image, eval, realtime), baseline (dsp, realtime: its logs are core's plain data), plot (image, io, train,
# eval, realtime), codegen (io, dsp, realtime, tune), registry (io, dsp, data, realtime: the
# compiled networks and their loops), jobs (registry, data, train, plot, nlohmann-json: a
# training run).
foreach(_room eval realtime data baseline plot codegen registry jobs)
  add_library(cacc_${_room} INTERFACE)
  add_library(cacc::${_room} ALIAS cacc_${_room})
  set_target_properties(cacc_${_room} PROPERTIES EXPORT_NAME ${_room})
endforeach()
target_link_libraries(cacc_eval INTERFACE cacc_core)
target_link_libraries(cacc_realtime INTERFACE cacc_dsp cacc_eval)
target_link_libraries(cacc_data INTERFACE cacc_io cacc_dsp cacc_image cacc_eval cacc_realtime)
target_link_libraries(cacc_baseline INTERFACE cacc_dsp cacc_realtime)
target_link_libraries(cacc_plot INTERFACE cacc_image cacc_io cacc_train cacc_eval cacc_realtime)
target_link_libraries(cacc_codegen INTERFACE cacc_io cacc_dsp cacc_realtime cacc_tune)
target_link_libraries(cacc_registry INTERFACE cacc_io cacc_dsp cacc_data cacc_realtime)
target_link_libraries(cacc_jobs INTERFACE cacc_registry cacc_data cacc_train cacc_plot
                                          nlohmann_json::nlohmann_json)

# cacc::native - opt-in: -march=native for a consumer's own code that includes cacc's kernels
# (cacc's targets carry no target flags; its own programs take CACC_ARCH_FLAGS).
add_library(cacc_native INTERFACE)
add_library(cacc::native ALIAS cacc_native)
set_target_properties(cacc_native PROPERTIES EXPORT_NAME native)
target_compile_options(cacc_native INTERFACE -march=native)

add_library(cacc INTERFACE)
add_library(cacc::cacc ALIAS cacc)
set_target_properties(cacc PROPERTIES EXPORT_NAME cacc)
target_link_libraries(cacc INTERFACE cacc_core cacc_io cacc_dsp cacc_image cacc_sim cacc_train
                                     cacc_tune cacc_eval cacc_realtime cacc_data cacc_baseline
                                     cacc_plot cacc_codegen cacc_registry cacc_jobs)

install(TARGETS cacc_core cacc_io cacc_dsp cacc_image cacc_sim cacc_train cacc_tune cacc_convert
        cacc_eval cacc_realtime cacc_data cacc_baseline cacc_plot cacc_codegen cacc_registry
        cacc_jobs cacc_native cacc EXPORT caccTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} PATTERN cli EXCLUDE)
install(EXPORT caccTargets NAMESPACE cacc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cacc)
configure_package_config_file(cmake/caccConfig.cmake.in
  ${PROJECT_BINARY_DIR}/caccConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cacc)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/caccConfigVersion.cmake
  COMPATIBILITY SameMajorVersion ARCH_INDEPENDENT)
install(FILES ${PROJECT_BINARY_DIR}/caccConfig.cmake ${PROJECT_BINARY_DIR}/caccConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cacc)

# ---------------------------------------------------------------------------
# Flags shared by everything built here (not exported to users).
# ---------------------------------------------------------------------------
add_library(cacc_build_flags INTERFACE)
separate_arguments(_cacc_arch UNIX_COMMAND "${CACC_ARCH_FLAGS}")
# -UNDEBUG: the assertions of the libraries cacc uses (nlohmann-json's) stay on in its programs,
# whatever the build type's flags say.
target_compile_options(cacc_build_flags INTERFACE ${_cacc_arch} -Wall -Wextra -UNDEBUG)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 warns about the deliberate self-initialisation inside its own _mm512_undefined_ps
  # (GCC bug 105593) and about memcpy ranges in std::string at -O3 (bug 105329): noise only.
  target_compile_options(cacc_build_flags INTERFACE -Wno-uninitialized -Wno-maybe-uninitialized
                                                    -Wno-restrict)
endif()
if(CACC_SANITIZE)
  # Without use-after-scope: its poisoning of every SIMD temporary in the kernels' inner loops
  # made a ThesisNet forward pass 94 ms instead of 23 ms (0.6 ms in Release), and the sanitizer
  # tests four times slower. Heap, stack and global overflows, use after free, leaks and all of
  # UBSan stay on.
  target_compile_options(cacc_build_flags INTERFACE
    -O1 -fsanitize=address,undefined -fno-sanitize-address-use-after-scope
    -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(cacc_build_flags INTERFACE -fsanitize=address,undefined)
  target_compile_definitions(cacc_build_flags INTERFACE CACC_SANITIZED=1)
endif()

if(CACC_BUILD_APPS OR CACC_BUILD_GENERATORS)
  find_package(CLI11 REQUIRED)
  # cacc::cli - the programs' command-line conventions (include/cacc/cli/, on CLI11), shared by
  # apps/ and generators/; cacc's own programs only: neither installed nor exported.
  add_library(cacc_cli INTERFACE)
  add_library(cacc::cli ALIAS cacc_cli)
  target_link_libraries(cacc_cli INTERFACE cacc_data CLI11::CLI11)
endif()
if(CACC_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(CACC_BUILD_GENERATORS)
  add_subdirectory(generators)
endif()
if(CACC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CACC_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(CACC_BUILD_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()

# The shipped default models (docs/default-model.md): for logs (cacc-predict, cacc-replay) and
# for thesis images (cacc-predict, cacc-evaluate).
install(FILES models/default.h5 models/default-image.h5 DESTINATION ${CMAKE_INSTALL_DATADIR}/cacc
        OPTIONAL)
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/cacc)
