# libFuzzer targets for every reader of outside input (docs/reliability.md): the model file, the
# log file, the tensor dataset, the thesis dataset's CSV files, a lab's CSV and MATLAB logs, PNG
# input, and the header cacc-export writes from a model's texts. Built only with
# -DCACC_BUILD_FUZZ=ON and clang (libFuzzer is clang's); CTest runs each for a fixed number of
# inputs from its seed corpus (-seed=1: the same inputs every run), what CI can afford.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "CACC_BUILD_FUZZ needs clang for libFuzzer: -DCMAKE_CXX_COMPILER=clang++")
endif()
set(CACC_FUZZ_RUNS 3000 CACHE STRING "inputs each fuzz target tries under CTest")

set(_ref ${PROJECT_SOURCE_DIR}/tests/reference)
set(_here ${CMAKE_CURRENT_SOURCE_DIR}/corpus)

# cacc_fuzz(NAME SEED_FILE...): fuzz_NAME from fuzz_NAME.cpp, its seeds copied into the build
# tree (libFuzzer adds what it finds to corpus/NAME/new, never to the repository).
function(cacc_fuzz name)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE cacc::cacc)
  set(_san -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
  # (-fconstexpr-steps: the viridis tables are computed at compile time, past clang's default)
  target_compile_options(fuzz_${name} PRIVATE ${_san} -O1 -g -fno-omit-frame-pointer
                                              -fconstexpr-steps=100000000)
  target_link_options(fuzz_${name} PRIVATE ${_san})
  set(_corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
  file(MAKE_DIRECTORY ${_corpus}/seed ${_corpus}/new ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
  file(COPY ${ARGN} DESTINATION ${_corpus}/seed)
  add_test(NAME fuzz.${name}
           COMMAND fuzz_${name} -runs=${CACC_FUZZ_RUNS} -seed=1 -timeout=30 -rss_limit_mb=4096
                   -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/artifacts/${name}-
                   ${_corpus}/new ${_corpus}/seed)
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz ENVIRONMENT
                       "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
endfunction()

# The HDF5 readers edit valid templates (h5_edit.hpp); their seeds are choice bytes, and with
# CACC_FUZZ_RAW=1 (by hand, docs/reliability.md) the template files are the seeds to mutate.
file(GLOB _edits ${_here}/edits/*)
function(cacc_fuzz_hdf5 name)
  cacc_fuzz(${name} ${_edits} ${ARGN})
  list(JOIN ARGN "|" _templates)
  target_compile_definitions(fuzz_${name} PRIVATE CACC_FUZZ_TEMPLATES="${_templates}")
endfunction()
cacc_fuzz_hdf5(model_file ${_ref}/layer_batchnorm.model.h5 ${_ref}/layer_conv1d.model.h5
               ${_ref}/layer_flatten_dense.model.h5)
cacc_fuzz_hdf5(log_file ${_ref}/log_h5py.h5 ${_here}/log_file/small.h5)
cacc_fuzz_hdf5(tensor_dataset ${_here}/tensor_dataset/small.h5)
file(GLOB _csv ${_here}/thesis_dataset/*)
cacc_fuzz(thesis_dataset ${_csv})
target_compile_definitions(fuzz_thesis_dataset PRIVATE
                           CACC_FUZZ_IMAGE="${_ref}/dsp/spec_0.png")
file(GLOB _csv_logs ${_here}/csv_log/*)
cacc_fuzz(csv_log ${_csv_logs})
target_link_libraries(fuzz_csv_log PRIVATE cacc::convert)
cacc_fuzz(png ${_ref}/dsp/spec_0.png ${_ref}/dsp/spec_5.png ${_here}/png/tiny.png)
cacc_fuzz(mat_log ${_ref}/log_scipy.mat)
target_link_libraries(fuzz_mat_log PRIVATE cacc::convert)
file(GLOB _header_texts ${_here}/model_header/*)
cacc_fuzz(model_header ${_header_texts})
