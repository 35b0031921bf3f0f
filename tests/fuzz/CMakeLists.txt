# The libFuzzer target. Added by tests/CMakeLists.txt only in a clang build configured with
# -DAFTERGLOW_FUZZ=ON (tests/fuzz/run.sh makes one); the engine is then compiled with
# -fsanitize=fuzzer-no-link,address through CMAKE_CXX_FLAGS, so its code is instrumented.
add_executable(afterglow_fuzz_config fuzz_config.cpp)
target_include_directories(afterglow_fuzz_config PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_options(afterglow_fuzz_config PRIVATE ${AG_WARNINGS} -fsanitize=fuzzer,address)
target_link_options(afterglow_fuzz_config PRIVATE -fsanitize=fuzzer,address)
target_link_libraries(afterglow_fuzz_config PRIVATE afterglow::engine)
