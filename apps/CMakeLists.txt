# The catalogue of compiled networks (include/cacc/registry/catalogue.hpp): one inference and one
# training translation unit per entry, generated here from its CACC_NETWORK lines into
# compiled/ (apps/compiled/*.cpp.in: instantiations only), so that each network is instantiated
# once and the two cores compile them in parallel.
set(_catalogue ${PROJECT_SOURCE_DIR}/include/cacc/registry/catalogue.hpp)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_catalogue})
file(STRINGS ${_catalogue} _cacc_entries REGEX "^  CACC_NETWORK\\(")
list(LENGTH _cacc_entries _cacc_networks)
if(_cacc_networks EQUAL 0)
  message(FATAL_ERROR "${_catalogue}: no CACC_NETWORK entry found")
endif()
math(EXPR _cacc_last "${_cacc_networks} - 1")
set(CACC_CATALOGUE_NET_SOURCES)
set(CACC_CATALOGUE_TRAIN_SOURCES)
foreach(I RANGE ${_cacc_last})
  configure_file(compiled/network.cpp.in compiled/network_${I}.cpp @ONLY)
  configure_file(compiled/train_network.cpp.in compiled/train_network_${I}.cpp @ONLY)
  list(APPEND CACC_CATALOGUE_NET_SOURCES ${CMAKE_CURRENT_BINARY_DIR}/compiled/network_${I}.cpp)
  list(APPEND CACC_CATALOGUE_TRAIN_SOURCES
       ${CMAKE_CURRENT_BINARY_DIR}/compiled/train_network_${I}.cpp)
endforeach()

# The compiled networks (cacc/registry/networks.hpp), each instantiated once, shared by every app.
add_library(cacc_app_common STATIC ${CACC_CATALOGUE_NET_SOURCES})
target_include_directories(cacc_app_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cacc_app_common PUBLIC cacc::cacc cacc_build_flags CLI11::CLI11)

# The --json output of cacc-predict, cacc-replay and cacc-evaluate: nlohmann-json compiled once.
add_library(cacc_json_report STATIC common/json_report.cpp)
target_include_directories(cacc_json_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cacc_json_report PUBLIC cacc::cacc cacc_build_flags
                                       PRIVATE nlohmann_json::nlohmann_json)

add_executable(cacc-predict cacc-predict.cpp)
target_link_libraries(cacc-predict PRIVATE cacc_app_common cacc_replay_loop cacc_json_report)
# The shipped default models: read from the source tree in a build, from share/cacc when installed.
# (an installed program looks beside its own bin/ first: the prefix is chosen at install time)
file(RELATIVE_PATH _cacc_relative_models ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_DATADIR}/cacc)
set(CACC_MODEL_DEFINES
  CACC_SOURCE_MODEL_DIR="${PROJECT_SOURCE_DIR}/models"
  CACC_BUILD_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  CACC_RELATIVE_MODEL_DIR="${_cacc_relative_models}"
  CACC_INSTALLED_MODEL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/cacc")
target_compile_definitions(cacc-predict PRIVATE ${CACC_MODEL_DEFINES})
install(TARGETS cacc-predict)

# The real-time loop on a log (cacc/registry/loops.hpp): every compiled streaming classifier
# instantiated once, for cacc-replay, cacc-calibrate and cacc-predict (it also replaces their
# operator new, to count allocations).
add_library(cacc_replay_loop STATIC compiled/loops.cpp)
target_include_directories(cacc_replay_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cacc_replay_loop PUBLIC cacc_app_common cacc::cacc cacc_build_flags)

add_executable(cacc-replay cacc-replay.cpp)
target_link_libraries(cacc-replay PRIVATE cacc_replay_loop cacc_json_report CLI11::CLI11)
target_compile_definitions(cacc-replay PRIVATE ${CACC_MODEL_DEFINES})
install(TARGETS cacc-replay)

add_executable(cacc-calibrate cacc-calibrate.cpp)
target_link_libraries(cacc-calibrate PRIVATE cacc_replay_loop CLI11::CLI11)
install(TARGETS cacc-calibrate)

add_executable(cacc-ensemble cacc-ensemble.cpp)
target_link_libraries(cacc-ensemble PRIVATE cacc_app_common)
install(TARGETS cacc-ensemble)

add_executable(cacc-mine cacc-mine.cpp)
target_link_libraries(cacc-mine PRIVATE cacc_replay_loop CLI11::CLI11)
install(TARGETS cacc-mine)

add_executable(cacc-convert cacc-convert.cpp)
target_link_libraries(cacc-convert PRIVATE cacc::convert cacc_build_flags CLI11::CLI11)
target_include_directories(cacc-convert PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
install(TARGETS cacc-convert)

add_executable(cacc-spectrogram cacc-spectrogram.cpp)
target_link_libraries(cacc-spectrogram PRIVATE cacc::cacc cacc_build_flags CLI11::CLI11)
target_include_directories(cacc-spectrogram PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
install(TARGETS cacc-spectrogram)

# Training: each network's trainer instantiated once.
# cacc-train's command line and data loading (no network in it), shared with the trial trainers.
add_library(cacc_train_main STATIC common/train_main.cpp compiled/train_kernels.cpp)
target_include_directories(cacc_train_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cacc_train_main PUBLIC cacc::cacc cacc_build_flags nlohmann_json::nlohmann_json
                                      PRIVATE CLI11::CLI11)

add_library(cacc_app_training STATIC ${CACC_CATALOGUE_TRAIN_SOURCES})
target_include_directories(cacc_app_training PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cacc_app_training PUBLIC cacc_train_main)
# The networks' training translation units leave the GEMMs to cacc_train_main (train_kernels.cpp).
target_compile_definitions(cacc_app_training PRIVATE CACC_TRAIN_EXTERN)

add_executable(cacc-train cacc-train.cpp)
target_link_libraries(cacc-train PRIVATE cacc_app_training cacc_replay_loop)
target_compile_definitions(cacc-train PRIVATE ${CACC_MODEL_DEFINES}) # its recipe's shipped model
install(TARGETS cacc-train)

# A trial trainer: cacc-train over one candidate network (a generated header). cacc-tune compiles
# one per candidate with exactly this target's flags, which CMake writes out here; the target
# itself (the example candidate) is built only on request (`--target cacc-trial`).
add_executable(cacc-trial EXCLUDE_FROM_ALL cacc-trial.cpp)
target_link_libraries(cacc-trial PRIVATE cacc_train_main)
target_compile_definitions(cacc-trial PRIVATE CACC_TRAIN_EXTERN)
find_program(CACC_CCACHE ccache)
set(_launcher "")
if(CACC_CCACHE)
  set(_launcher ${CACC_CCACHE})
endif()
set(_trial cacc-trial)
set(_defs $<TARGET_PROPERTY:${_trial},COMPILE_DEFINITIONS>)
set(_opts $<TARGET_PROPERTY:${_trial},COMPILE_OPTIONS>)
set(_lopts $<TARGET_PROPERTY:${_trial},LINK_OPTIONS>)
string(TOUPPER "${CMAKE_BUILD_TYPE}" _bt)
separate_arguments(_cflags UNIX_COMMAND "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_bt}}")
set(_includes
    $<REMOVE_DUPLICATES:$<FILTER:$<TARGET_PROPERTY:${_trial},INCLUDE_DIRECTORIES>,EXCLUDE,^/usr/include/?$>>)
# The headers every candidate includes, precompiled with the candidates' own flags (GCC's .gch
# beside a copy of apps/tune/trial_pch.hpp, which the compile line names first with -include):
# a candidate then parses only its own header. Built with cacc-tune; a compiler that cannot use
# it (or a missing .gch) reads the header as text, the same code.
set(_pch_include "")
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(_pch_dir ${PROJECT_BINARY_DIR}/share/cacc/tune/pch)
  configure_file(tune/trial_pch.hpp ${_pch_dir}/trial_pch.hpp COPYONLY)
  add_custom_command(OUTPUT ${_pch_dir}/trial_pch.hpp.gch
    COMMAND ${CMAKE_CXX_COMPILER} ${_cflags} ${CMAKE_CXX20_STANDARD_COMPILE_OPTION} ${_opts}
            "$<$<BOOL:${_defs}>:-D$<JOIN:${_defs},;-D>>" "-I$<JOIN:${_includes},;-I>"
            -MD -MF ${_pch_dir}/trial_pch.d -x c++-header ${_pch_dir}/trial_pch.hpp
            -o ${_pch_dir}/trial_pch.hpp.gch
    DEPENDS ${_pch_dir}/trial_pch.hpp DEPFILE ${_pch_dir}/trial_pch.d
    COMMENT "Precompiling cacc-tune's candidate headers" COMMAND_EXPAND_LISTS VERBATIM)
  add_custom_target(cacc_trial_pch DEPENDS ${_pch_dir}/trial_pch.hpp.gch)
  set(_pch_include "-include\n${_pch_dir}/trial_pch.hpp")
endif()
list(JOIN _cflags "\n" _cflags)
foreach(_space thesis-space.json families-space.json)
  configure_file(tune/${_space} ${PROJECT_BINARY_DIR}/share/cacc/tune/${_space} COPYONLY)
  install(FILES tune/${_space} DESTINATION ${CMAKE_INSTALL_DATADIR}/cacc/tune)
endforeach()

# (Not built by default under the sanitizers: its end-to-end tests run in the Release build,
# tests/CMakeLists.txt.)
if(CACC_SANITIZE)
  add_executable(cacc-tune EXCLUDE_FROM_ALL cacc-tune.cpp)
else()
  add_executable(cacc-tune cacc-tune.cpp)
endif()
# OpenSSL's libcrypto: the SHA-256 of each built trial trainer (apps/tune/candidates.hpp).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_link_libraries(cacc-tune PRIVATE cacc::io cacc::image cacc::tune cacc_build_flags
                                        CLI11::CLI11 OpenSSL::Crypto)
add_dependencies(cacc-tune cacc_train_main cacc-train)
if(TARGET cacc_trial_pch)
  add_dependencies(cacc-tune cacc_trial_pch)
endif()
# --backend mpi when MPI is there (libopenmpi-dev); without it cacc-tune says so and runs locally.
find_package(MPI COMPONENTS C QUIET)
if(MPI_C_FOUND)
  target_link_libraries(cacc-tune PRIVATE MPI::MPI_C)
  target_compile_definitions(cacc-tune PRIVATE CACC_WITH_MPI OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
endif()
install(TARGETS cacc-tune)

# The two toolchain files cacc-tune reads (the build tree's, and the installed one) share all but
# where cacc's own files are: the compiler, the flags, the libraries.
set(_tc_compiler "[compiler]
${CMAKE_CXX_COMPILER}
[version]
${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}
[launcher]
${_launcher}")
set(_tc_flags "${_cflags}
${CMAKE_CXX20_STANDARD_COMPILE_OPTION}
$<JOIN:${_opts},\n>
$<$<BOOL:${_defs}>:-D$<JOIN:${_defs},\n-D>>")
set(_tc_libraries "$<JOIN:${HDF5_C_LIBRARIES},\n>
$<TARGET_FILE:opencv_imgcodecs>
$<TARGET_FILE:opencv_imgproc>
$<TARGET_FILE:opencv_core>
$<JOIN:${PNG_LIBRARIES},\n>
${CACC_FFTW_LIBRARY}
${CACC_DEFLATE_LIBRARY}
-pthread")
file(GENERATE OUTPUT ${PROJECT_BINARY_DIR}/share/cacc/tune/toolchain.txt CONTENT
"# cacc-tune's compile and link of a trial trainer (docs/tuning.md); one argument per line.
${_tc_compiler}
[source]
${CMAKE_CURRENT_SOURCE_DIR}/cacc-trial.cpp
[compile]
${_tc_flags}
-I$<JOIN:${_includes},\n-I>
${_pch_include}
[link]
$<JOIN:${_lopts},\n>
$<TARGET_FILE:cacc_train_main>
${_tc_libraries}
")

# The installed toolchain: cacc's own files where they are installed, named relative to the
# toolchain file (@TOOLCHAIN_DIR@, cacc/tune/toolchain.hpp), so that a prefix chosen at install
# time (cmake --install --prefix P) works too; no precompiled header.
file(RELATIVE_PATH _to_prefix /p/${CMAKE_INSTALL_DATADIR}/cacc/tune /p)
set(_inst "@TOOLCHAIN_DIR@/${_to_prefix}")
set(_inst_includes $<FILTER:${_includes},EXCLUDE,^${PROJECT_SOURCE_DIR}/>)
set(_tune_src ${CMAKE_INSTALL_DATADIR}/cacc/tune/src)
file(GENERATE OUTPUT ${PROJECT_BINARY_DIR}/install-tune/toolchain.txt CONTENT
"# cacc-tune's compile and link of a trial trainer, installed (docs/tuning.md); one argument per
# line.
${_tc_compiler}
[source]
@TOOLCHAIN_DIR@/src/apps/cacc-trial.cpp
[compile]
${_tc_flags}
-I@TOOLCHAIN_DIR@/src/apps
-I${_inst}${CMAKE_INSTALL_INCLUDEDIR}
-I$<JOIN:${_inst_includes},\n-I>
[link]
$<JOIN:${_lopts},\n>
${_inst}${CMAKE_INSTALL_LIBDIR}/cacc/$<TARGET_FILE_NAME:cacc_train_main>
${_tc_libraries}
")
# What the installed toolchain names: cacc-tune runs a search from the install prefix.
install(FILES ${PROJECT_BINARY_DIR}/install-tune/toolchain.txt
        DESTINATION ${CMAKE_INSTALL_DATADIR}/cacc/tune)
install(TARGETS cacc_train_main ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}/cacc)
install(FILES cacc-trial.cpp DESTINATION ${_tune_src}/apps)
install(FILES common/train_main.hpp DESTINATION ${_tune_src}/apps/common)
install(FILES tune/example_candidate.hpp DESTINATION ${_tune_src}/apps/tune)

add_executable(cacc-evaluate cacc-evaluate.cpp)
target_link_libraries(cacc-evaluate PRIVATE cacc_app_common cacc_json_report cacc::cacc CLI11::CLI11)
target_compile_definitions(cacc-evaluate PRIVATE ${CACC_MODEL_DEFINES})
install(TARGETS cacc-evaluate)

add_executable(cacc-threshold cacc-threshold.cpp)
target_link_libraries(cacc-threshold PRIVATE cacc::cacc cacc_build_flags CLI11::CLI11)
install(TARGETS cacc-threshold)

add_executable(cacc-baseline cacc-baseline.cpp)
target_link_libraries(cacc-baseline PRIVATE cacc_app_common cacc::cacc CLI11::CLI11)
install(TARGETS cacc-baseline)

add_executable(cacc-export cacc-export.cpp)
target_link_libraries(cacc-export PRIVATE cacc_app_common cacc::cacc CLI11::CLI11)
install(TARGETS cacc-export)
