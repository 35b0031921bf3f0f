# The libFuzzer targets. Added by tests/CMakeLists.txt only in a clang build configured with
# -DAFTERGLOW_FUZZ=ON (tests/fuzz/run.sh makes one); the engine is then compiled with
# -fsanitize=fuzzer-no-link,address through CMAKE_CXX_FLAGS, so its code is instrumented.
# One target per input the engine reads: graph configs, EXR frames, .cube LUTs, glTF
# scenes, camera files.
foreach(kind config exr cube gltf camera)
  add_executable(afterglow_fuzz_${kind} fuzz_${kind}.cpp)
  target_include_directories(afterglow_fuzz_${kind} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_compile_options(afterglow_fuzz_${kind} PRIVATE ${AG_WARNINGS} -fsanitize=fuzzer,address)
  target_link_options(afterglow_fuzz_${kind} PRIVATE -fsanitize=fuzzer,address)
  target_link_libraries(afterglow_fuzz_${kind} PRIVATE afterglow::engine)
endforeach()
