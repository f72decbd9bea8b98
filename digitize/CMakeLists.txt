# The TFLite schema subset is compiled with Debian's flatc at build time.
find_program(FLATC flatc REQUIRED)
set(TFLITE_SCHEMA ${CMAKE_CURRENT_SOURCE_DIR}/tflite/tflite_subset.fbs)
set(TFLITE_GENERATED_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(TFLITE_GENERATED ${TFLITE_GENERATED_DIR}/tflite_subset_generated.h)
add_custom_command(
  OUTPUT ${TFLITE_GENERATED}
  COMMAND ${FLATC} --cpp --scoped-enums -o ${TFLITE_GENERATED_DIR} ${TFLITE_SCHEMA}
  DEPENDS ${TFLITE_SCHEMA}
  COMMENT "flatc: TFLite schema subset")
add_custom_target(divelab_tflite_schema DEPENDS ${TFLITE_GENERATED})

find_package(OpenCV REQUIRED COMPONENTS core imgproc dnn video)
add_library(divelab_digitize depthwise_layer.cc import.cc markers.cc person_detector.cc pose.cc tracking.cc
            tflite_model.cc)
add_dependencies(divelab_digitize divelab_tflite_schema)
target_include_directories(divelab_digitize SYSTEM PUBLIC ${TFLITE_GENERATED_DIR})
target_link_libraries(divelab_digitize PUBLIC divelab_capture divelab_core Eigen3::Eigen ${OpenCV_LIBS}
  PRIVATE fmt::fmt spdlog::spdlog)
# The depthwise kernel relies on loop vectorisation, which GCC 12 does only at -O3.
# (Its own optimisation level: the precompiled headers, built at the target's
# level, do not fit it in a Debug build.)
set_source_files_properties(depthwise_layer.cc PROPERTIES COMPILE_OPTIONS "-O3"
                            SKIP_PRECOMPILE_HEADERS ON)
