# libFuzzer harnesses for every parser of untrusted input (DIVELAB_FUZZ=ON,
# clang only). scripts/fuzz runs them; scripts/test runs each briefly.
set(divelab_fuzzers landmark_csv config import advise_inputs calibration_json tflite video)
foreach(name ${divelab_fuzzers})
  add_executable(fuzz_${name} ${name}_fuzz.cc)
  target_link_libraries(fuzz_${name} PRIVATE divelab_pipeline)
  target_compile_definitions(fuzz_${name} PRIVATE DIVELAB_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
