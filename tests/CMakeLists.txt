find_package(Boost 1.74 REQUIRED COMPONENTS unit_test_framework)

# The thesis's real training set (never committed): tests that need it skip when it is absent.
set(CACC_THESIS_DATA "${PROJECT_SOURCE_DIR}/../shared/thesis-data" CACHE PATH
    "Directory of the thesis dataset (Train/, Train.csv, ...)")

# One Boost.Test module per area; a module may span several translation units so that each
# network is instantiated in one place and the two cores compile in parallel.
function(cacc_test_module name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE cacc::cacc cacc_build_flags Boost::unit_test_framework)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE BOOST_TEST_DYN_LINK
    CACC_REFERENCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/reference"
    CACC_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
    CACC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    CACC_THESIS_DATA="${CACC_THESIS_DATA}")
endfunction()
function(cacc_test name)
  cacc_test_module(${name} ${ARGN})
  add_test(NAME ${name} COMMAND ${name} --log_level=test_suite)
endfunction()

cacc_test(test_layers test_layers.cpp)
cacc_test(test_networks main_networks.cpp test_thesis_net.cpp test_tuned_net.cpp test_odd_net.cpp
          test_profile_net.cpp)
cacc_test(test_model_file test_model_file.cpp)
cacc_test(test_dsp test_dsp.cpp)
cacc_test(test_log_file test_log_file.cpp)
cacc_test(test_data test_data.cpp test_predict.cpp)
cacc_test(test_sim test_sim.cpp)
cacc_test(test_train test_train.cpp test_train_fit.cpp test_jobs.cpp)
target_link_libraries(test_train PRIVATE cacc::train)
cacc_test(test_realtime test_realtime.cpp)
cacc_test(test_baseline test_baseline.cpp)
cacc_test(test_tune test_tune.cpp)
cacc_test(test_tensorboard test_tensorboard.cpp)
cacc_test(test_eval test_eval.cpp)
cacc_test(test_convert test_convert.cpp)
target_link_libraries(test_convert PRIVATE cacc::convert)
if(CACC_BUILD_APPS AND CACC_BUILD_GENERATORS)
  # The apps end to end: one module, a file per program, and a CTest entry per suite (or per
  # case where a suite holds more than one long case) so that the cores share them.
  cacc_test_module(test_cli cli/main.cpp cli/predict.cpp cli/spectrogram.cpp cli/dataset.cpp cli/train.cpp
            cli/profile.cpp cli/baselines.cpp cli/replay.cpp cli/convert.cpp cli/json.cpp
            cli/safety.cpp cli/robot.cpp)
  set(CACC_CLI_TESTS
    cacc_predict shipped_model shipped_image_model cacc_spectrogram simulate_and_dataset
    train_and_evaluate
    profile_net/profile_net_trains_on_images_and_runs_on_logs
    profile_net/profile_arm_net_sees_the_whole_arm
    profile_net/an_ensemble_trains_as_one_model_and_predicts_its_members_mean
    profile_net/the_default_recipe_fine_tunes_the_shipped_model_on_a_thesis_directory cacc_threshold
    cacc_baseline cacc_replay
    cacc_replay_detection cacc_convert json_outputs safe_outputs loop_inputs own_robot)
  foreach(t IN LISTS CACC_CLI_TESTS)
    string(REPLACE "/" "." name "cli.${t}")
    add_test(NAME ${name} COMMAND test_cli --run_test=${t} --log_level=test_suite)
  endforeach()
  # Every test case of the module is in one of the entries above.
  add_test(NAME cli.every_case_has_an_entry
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:test_cli> "-DENTRIES=${CACC_CLI_TESTS}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_entries.cmake)
  add_dependencies(test_cli cacc-predict cacc-spectrogram cacc-simulate cacc-dataset cacc-train
                   cacc-evaluate cacc-threshold cacc-baseline cacc-replay cacc-calibrate cacc-mine cacc-ensemble cacc-export
                   cacc-convert)
  if(NOT CACC_SANITIZE)
    add_dependencies(test_cli cacc-tune)
  endif()
  # The shipped model on fresh simulated logs must find at least this share of the collisions
  # with at most this many false alarms a minute (docs/default-model.md gives the measured figures).
  target_compile_definitions(test_cli PRIVATE CACC_DEFAULT_MODEL_MIN_RECALL=0.9
                                           CACC_DEFAULT_MODEL_MAX_FALSE_ALARMS_PER_MIN=1.5)
  target_link_libraries(test_cli PRIVATE opencv_imgcodecs cacc::convert nlohmann_json::nlohmann_json)
  # cacc-tune end to end (local and MPI) runs in the Release build only: under the sanitizers
  # its time goes to compiling candidates with the sanitizer flags (174 s and 177 s of the CI's
  # sanitizer stage), not to running cacc's code; the tuning library's own tests (test_tune)
  # run under them.
  if(NOT CACC_SANITIZE)
    cacc_test(test_tune_cli test_tune_cli.cpp)
    add_dependencies(test_tune_cli cacc-tune cacc-train cacc-simulate cacc-dataset)
    # cacc-tune --backend mpi under mpirun (when MPI is there; cacc-tune is built with it then)
    find_package(MPI COMPONENTS C QUIET)
    if(MPI_C_FOUND AND MPIEXEC_EXECUTABLE)
      cacc_test(test_tune_mpi test_tune_mpi.cpp)
      add_dependencies(test_tune_mpi cacc-tune cacc-train cacc-simulate cacc-dataset)
      target_compile_definitions(test_tune_mpi PRIVATE CACC_MPIEXEC="${MPIEXEC_EXECUTABLE}")
    endif()
  endif()
endif()

# A program built from a cacc-export header.
if(CACC_BUILD_APPS)
  set(generated ${CMAKE_CURRENT_BINARY_DIR}/generated)
  add_custom_command(OUTPUT ${generated}/thesis_net_model.hpp
    COMMAND ${CMAKE_COMMAND} -E make_directory ${generated}
    COMMAND cacc-export --model ${CMAKE_CURRENT_SOURCE_DIR}/reference/thesis_net.model.h5
            --out ${generated}/thesis_net_model.hpp --namespace fixture_model
    DEPENDS cacc-export ${CMAKE_CURRENT_SOURCE_DIR}/reference/thesis_net.model.h5)
  cacc_test(test_export test_export.cpp ${generated}/thesis_net_model.hpp)
  target_include_directories(test_export PRIVATE ${generated})
endif()

# What follows checks the build, the sources and the installed package, not running code: it is
# the same under the sanitizers, so it runs in the Release build only (the CI runs both).
if(NOT CACC_SANITIZE)

# Layers that do not fit must stop the build with the layer's own message.
function(cacc_compile_fail name message)
  add_executable(compile_fail_${name} EXCLUDE_FROM_ALL compile_fail/${name}.cpp)
  target_link_libraries(compile_fail_${name} PRIVATE cacc::core)
  add_test(NAME compile_fail_${name}
    COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target compile_fail_${name})
  set_tests_properties(compile_fail_${name} PROPERTIES PASS_REGULAR_EXPRESSION "${message}"
                       RESOURCE_LOCK build_tree)
endfunction()
cacc_compile_fail(dense_without_flatten "Dense needs a flat input")
cacc_compile_fail(pool_too_large "MaxPool2D window is larger than its input")
cacc_compile_fail(even_kernel "Conv2D kernel must be odd")
cacc_compile_fail(conv1d_on_image "Conv1D needs a 1 x W x C input")

# The inference engine's headers (core, kernels, layers) stay clean under -Wconversion -Wshadow:
# a warning there stops the build (and so the CI).
add_executable(strict_core_warnings strict/core_warnings.cpp)
target_link_libraries(strict_core_warnings PRIVATE cacc::core cacc_build_flags)
target_compile_options(strict_core_warnings PRIVATE -O0 -Wconversion -Wshadow -Werror)
add_test(NAME strict_core_warnings COMMAND strict_core_warnings)

# Every include of include/cacc/ follows the rooms table of docs/architecture.md.
add_test(NAME layering COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-layering.sh ${PROJECT_SOURCE_DIR})

# The Python package (python/cacc) against the apps: its readers and writers on files the apps
# wrote and read; the PyTorch round trip where python3-torch is installed (skipped, saying so,
# where not, as both are without numpy and h5py).
# Debian's interpreter first, whose python3-* packages install-deps.sh installs.
find_program(CACC_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(CACC_PYTHON3 NAMES python3)
if(CACC_PYTHON3 AND CACC_BUILD_APPS AND CACC_BUILD_GENERATORS)
  foreach(_py formats torch)
    add_test(NAME python.${_py}
      COMMAND ${CMAKE_COMMAND} -E env PYTHONDONTWRITEBYTECODE=1 CACC_BIN=${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
              CACC_SOURCE=${PROJECT_SOURCE_DIR}
              ${CACC_PYTHON3} ${PROJECT_SOURCE_DIR}/python/tests/test_${_py}.py)
    set_tests_properties(python.${_py} PROPERTIES SKIP_RETURN_CODE 77)
  endforeach()
endif()

# The installed package works with find_package(cacc).
add_test(NAME install_and_find_package
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package_consumer/run.sh ${PROJECT_BINARY_DIR}
          ${CMAKE_CURRENT_SOURCE_DIR}/package_consumer ${PROJECT_BINARY_DIR}/package_consumer)
set_tests_properties(install_and_find_package PROPERTIES PASS_REGULAR_EXPRESSION "0.3333 0.3333 0.3333"
                     RESOURCE_LOCK build_tree)

# cacc-tune runs a search from an install prefix chosen at install time (its toolchain, trial
# source, headers and library are installed).
if(CACC_BUILD_APPS AND CACC_BUILD_GENERATORS)
  add_test(NAME installed_tune
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package_consumer/installed_tune.sh ${PROJECT_BINARY_DIR}
            ${PROJECT_BINARY_DIR}/installed_tune ${PROJECT_SOURCE_DIR})
  set_tests_properties(installed_tune PROPERTIES
    PASS_REGULAR_EXPRESSION "installed cacc-tune: search completed" RESOURCE_LOCK build_tree)
endif()

# examples/control_loop built against the installed package with an exported default model: it
# must report the impact as a Collision, and no tick may hang. The bound on the slowest tick is a
# guard against a stall, not a speed target (cacc-bench measures those): ctest runs other tests
# beside it on the same cores.
set(CACC_EXAMPLE_MAX_TICK_US 20000 CACHE STRING "control_loop_example's bound on its slowest tick")
if(CACC_BUILD_APPS)
  add_test(NAME control_loop_example
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package_consumer/control_loop.sh ${PROJECT_BINARY_DIR}
            ${PROJECT_SOURCE_DIR}/examples/control_loop ${PROJECT_BINARY_DIR}/control_loop_example
            ${CACC_EXAMPLE_MAX_TICK_US})
  set_tests_properties(control_loop_example PROPERTIES RESOURCE_LOCK build_tree)
endif()

endif() # NOT CACC_SANITIZE

# The longest tests start first, so that two cores finish together (ctest orders a fresh build's
# tests by COST; later runs use the times they measured).
set(_cacc_long test_train test_realtime test_sim)
if(TARGET test_cli)
  list(APPEND _cacc_long cli.shipped_model cli.cacc_baseline cli.cacc_replay
       cli.train_and_evaluate cli.simulate_and_dataset)
endif()
foreach(_t test_tune_cli test_tune_mpi)
  if(TARGET ${_t})
    list(APPEND _cacc_long ${_t})
  endif()
endforeach()
set_tests_properties(${_cacc_long} PROPERTIES COST 100)

# No test writes into the user's own decoded-input cache (~/.cache/cacc, data/input_cache.hpp):
# they share one in the build tree, which a fresh build starts empty.
get_property(_cacc_tests DIRECTORY PROPERTY TESTS)
set_property(TEST ${_cacc_tests} APPEND PROPERTY ENVIRONMENT
             "CACC_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/input-cache")
