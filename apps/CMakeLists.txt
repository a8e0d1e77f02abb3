

# The compiled networks, each instantiated once, shared by every app.
add_library(cacc_app_common STATIC common/registry.cpp common/net_thesis.cpp common/net_tuned.cpp)
target_include_directories(cacc_app_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cacc_app_common PUBLIC cacc::cacc cacc_build_flags CLI11::CLI11)

add_executable(cacc-predict cacc-predict.cpp)
target_link_libraries(cacc-predict PRIVATE cacc_app_common)
# The shipped default model: read from the source tree in a build, from share/cacc when installed.
set(CACC_MODEL_DEFINES
  CACC_SOURCE_MODEL="${PROJECT_SOURCE_DIR}/models/default.h5"
  CACC_INSTALLED_MODEL="${CMAKE_INSTALL_FULL_DATADIR}/cacc/default.h5")
target_compile_definitions(cacc-predict PRIVATE ${CACC_MODEL_DEFINES})
install(TARGETS cacc-predict)

# The real-time loop on a log (ThesisNet instantiated here for its streaming classifier).
add_executable(cacc-replay cacc-replay.cpp)
target_link_libraries(cacc-replay PRIVATE cacc::cacc cacc_build_flags CLI11::CLI11)
target_include_directories(cacc-replay PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(cacc-replay PRIVATE ${CACC_MODEL_DEFINES})
install(TARGETS cacc-replay)

add_executable(cacc-spectrogram cacc-spectrogram.cpp)
target_link_libraries(cacc-spectrogram PRIVATE cacc::cacc cacc_build_flags CLI11::CLI11)
target_include_directories(cacc-spectrogram PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
install(TARGETS cacc-spectrogram)

# Training: each network's trainer instantiated once.
add_library(cacc_app_training STATIC common/train_thesis.cpp common/train_tuned.cpp)
target_include_directories(cacc_app_training PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cacc_app_training PUBLIC cacc::cacc cacc_build_flags)

add_executable(cacc-train cacc-train.cpp)
target_link_libraries(cacc-train PRIVATE cacc_app_training CLI11::CLI11)
install(TARGETS cacc-train)

add_executable(cacc-evaluate cacc-evaluate.cpp)
target_link_libraries(cacc-evaluate PRIVATE cacc_app_common cacc::cacc CLI11::CLI11)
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
