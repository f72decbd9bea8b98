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
# OpenBLAS for the 1x1 convolutions: Debian's pthread build (its kernels picked
# for the CPU at run time). Not the serial build: that one is not safe to call
# from two threads at once (measured: two frames in flight gave different
# landmarks run to run), and the layer calls it from OpenCV's threads, with
# OpenBLAS's own threading off. Found by its own folder, not the system's
# libblas alternative, which may point at another BLAS.
find_path(OPENBLAS_INCLUDE_DIR cblas.h
  PATHS /usr/include/${CMAKE_LIBRARY_ARCHITECTURE}/openblas-pthread NO_DEFAULT_PATH REQUIRED)
find_library(OPENBLAS_LIBRARY openblas
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/openblas-pthread NO_DEFAULT_PATH REQUIRED)
# tflite/: the inference engine (the model loader, its layers and kernels);
# the rest: the pose backend on it, the marker backend, imports, tracking.
add_library(divelab_digitize import.cc markers.cc median_background.cc person_detector.cc pose.cc
            silhouette.cc tracking.cc
            tflite/depthwise_layer.cc tflite/pointwise_layer.cc tflite/tflite_model.cc)
add_dependencies(divelab_digitize divelab_tflite_schema)
target_include_directories(divelab_digitize SYSTEM PUBLIC ${TFLITE_GENERATED_DIR})
target_link_libraries(divelab_digitize PUBLIC divelab_capture divelab_core Eigen3::Eigen ${OpenCV_LIBS}
  PRIVATE fmt::fmt spdlog::spdlog ${OPENBLAS_LIBRARY})
set_source_files_properties(tflite/pointwise_layer.cc PROPERTIES INCLUDE_DIRECTORIES ${OPENBLAS_INCLUDE_DIR})
# The depthwise kernel and the 1x1 layer's bias-and-clamp rely on loop
# vectorisation, which GCC 12 does only at -O3. (Their own optimisation level:
# the precompiled headers, built at the target's level, do not fit them in a
# Debug build.)
set_source_files_properties(tflite/depthwise_layer.cc tflite/pointwise_layer.cc PROPERTIES COMPILE_OPTIONS "-O3"
                            SKIP_PRECOMPILE_HEADERS ON)
