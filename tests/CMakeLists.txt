find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB AG_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/e2e/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_executable(afterglow_tests ${AG_TEST_SOURCES})
target_compile_options(afterglow_tests PRIVATE ${AG_WARNINGS})
target_include_directories(afterglow_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(afterglow_tests PRIVATE afterglow::engine GTest::gtest GTest::gtest_main
                      OpenEXR::OpenEXR)
target_compile_definitions(afterglow_tests PRIVATE ${AG_SOURCE_DIR_DEFINES}
    AG_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    AG_CLI_PATH="$<TARGET_FILE:afterglow>"
    AG_EMBED_SAMPLE_PATH="$<TARGET_FILE:afterglow-embed>")
add_dependencies(afterglow_tests afterglow afterglow-embed)
# The ocio node's truth is OpenColorIO's own CPU processor (tests/unit/test_ocio.cpp).
if(TARGET afterglow_ocio)
  target_link_libraries(afterglow_tests PRIVATE PkgConfig::AG_OCIO)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/unit/test_ocio.cpp PROPERTIES
                              COMPILE_DEFINITIONS AG_HAVE_OCIO=1)
endif()

# `make test-sanitize` (AFTERGLOW_SANITIZE=ON with -fsanitize=address,undefined in the
# flags): glslang is built without RTTI, so UBSan's vptr check cannot read its type info
# in the one file that uses it.
# The driver and the layers stay loaded to the end there, so LeakSanitizer can name what
# they hold (engine/vk/context.cpp, keep_vulkan_libraries).
if(AFTERGLOW_SANITIZE)
  set_source_files_properties(${PROJECT_SOURCE_DIR}/engine/vk/shader_compiler.cpp
      DIRECTORY ${PROJECT_SOURCE_DIR} PROPERTIES COMPILE_OPTIONS -fno-sanitize=vptr)
  set_property(SOURCE ${PROJECT_SOURCE_DIR}/engine/vk/context.cpp DIRECTORY ${PROJECT_SOURCE_DIR}
      APPEND PROPERTY COMPILE_DEFINITIONS AFTERGLOW_KEEP_VULKAN_LIBRARIES)
endif()

# Every Vulkan test runs on lavapipe with validation and synchronisation validation.
set(AG_TEST_ENV
    "VK_ICD_FILENAMES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json"
    "AFTERGLOW_VALIDATION=1"
    "VK_LAYER_ENABLES=VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT:VALIDATION_CHECK_ENABLE_SYNCHRONIZATION_VALIDATION_QUEUE_SUBMIT"
    "LP_NUM_THREADS=2"
    "AFTERGLOW_SHADER_CACHE=${PROJECT_BINARY_DIR}/shader-cache")
# gtest_discover_tests (CMake 3.25) hands a list-valued ENVIRONMENT on as its first entry
# only, so the environment goes in front of the command instead: `env A=1 B=2 test ...`.
set(AG_TEST_LAUNCHER /usr/bin/env ${AG_TEST_ENV})
set_target_properties(afterglow_tests PROPERTIES CROSSCOMPILING_EMULATOR "${AG_TEST_LAUNCHER}")
gtest_discover_tests(afterglow_tests PROPERTIES TIMEOUT 300 DISCOVERY_TIMEOUT 60)

# ---- the package (tests/embed): the embedding sample built against `cmake --install` of
# this build (find_package), and a project that add_subdirectory()s afterglow, built; both
# run the sample and compare its frame with the CLI's.
add_test(NAME embed_find_package
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/embed/find_package.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR})
add_test(NAME embed_add_subdirectory
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/embed/add_subdirectory.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR} "${CMAKE_BUILD_TYPE}" "${CMAKE_CXX_COMPILER_LAUNCHER}")
set_tests_properties(embed_find_package embed_add_subdirectory PROPERTIES
    ENVIRONMENT "${AG_TEST_ENV}" TIMEOUT 900 LABELS package)
# docs/embedding.md's code (tests/embed/doc_code.cpp extracts it at build time): the
# walkthrough's blocks joined are a host program, run under validation and synchronisation
# validation; each fragment is compiled (an object library: fragments are not linked).
add_executable(afterglow_doc_code embed/doc_code.cpp)
set(AG_DOC_CODE ${CMAKE_CURRENT_BINARY_DIR}/doc_code)
add_custom_command(OUTPUT ${AG_DOC_CODE}/walkthrough.cpp ${AG_DOC_CODE}/fragments.cpp
    COMMAND ${CMAKE_COMMAND} -E make_directory ${AG_DOC_CODE}
    COMMAND afterglow_doc_code ${PROJECT_SOURCE_DIR}/docs/embedding.md ${AG_DOC_CODE}
    DEPENDS afterglow_doc_code ${PROJECT_SOURCE_DIR}/docs/embedding.md)
add_executable(afterglow-walkthrough ${AG_DOC_CODE}/walkthrough.cpp)
add_library(afterglow_doc_fragments OBJECT ${AG_DOC_CODE}/fragments.cpp)
foreach(t afterglow-walkthrough afterglow_doc_fragments)
  target_compile_options(${t} PRIVATE ${AG_WARNINGS})
  target_link_libraries(${t} PRIVATE afterglow::engine)
endforeach()
add_test(NAME embed_walkthrough COMMAND afterglow-walkthrough)
set_tests_properties(embed_walkthrough PROPERTIES ENVIRONMENT "${AG_TEST_ENV}" TIMEOUT 300)

# ---- fuzzing (tests/fuzz) ---------------------------------------------------------
# The libFuzzer target needs clang. In a clang build made with -DAFTERGLOW_FUZZ=ON (what
# tests/fuzz/run.sh configures) it is a target of its own; in any other build with
# clang++ on the PATH, the ctests `fuzz_<kind>` (label `fuzz`) build them in a separate
# directory and run each briefly. `ctest -L fuzz` runs only that; `ctest -LE fuzz` skips it.
# Crashing inputs go to tests/data/fuzz-regressions/, which the gtest
# ConfigFuzz.RegressionsAndSeedsReplay replays in every build.
if(AFTERGLOW_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_subdirectory(fuzz)
elseif(NOT AFTERGLOW_FUZZ)
  find_program(AG_CLANGXX NAMES clang++ clang++-14)
  if(AG_CLANGXX)
    # config 20 s, the input readers 10 s each; the first one builds the clang tree (the
    # others wait for it through RESOURCE_LOCK and then only link their own main).
    foreach(kind config exr cube gltf camera)
      set(seconds 10)
      if(kind STREQUAL "config")
        set(seconds 20)
      endif()
      add_test(NAME fuzz_${kind} COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run.sh ${seconds} ${kind})
      set_tests_properties(fuzz_${kind} PROPERTIES LABELS fuzz TIMEOUT 900 RESOURCE_LOCK fuzz_build
          ENVIRONMENT "AG_FUZZ_BUILD_DIR=${PROJECT_BINARY_DIR}/fuzz-clang;AG_FUZZ_CXX=${AG_CLANGXX}")
    endforeach()
  endif()
endif()

# ---- CLI sequence arithmetic (issue 14): the sources under test are the CLI's own ------
target_sources(afterglow_tests PRIVATE ${PROJECT_SOURCE_DIR}/samples/cli/frame_range.cpp
               ${PROJECT_SOURCE_DIR}/samples/cli/warmup.cpp)
# HDR outputs (issue 28): the CLI's output encodings, the viewer's swapchain choice.
target_sources(afterglow_tests PRIVATE ${PROJECT_SOURCE_DIR}/samples/cli/output_encoding.cpp
               ${PROJECT_SOURCE_DIR}/samples/viewer/swapchain_format.cpp)
target_include_directories(afterglow_tests PRIVATE ${PROJECT_SOURCE_DIR})
# The farm test: the same shot as a Slurm job array on a single-node Slurm the script
# starts and stops itself (root, slurm-wlm + munge). `ctest -L farm` runs only it.
add_test(NAME farm_slurm_array
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/farm/slurm_array.sh $<TARGET_FILE:afterglow>)
set_tests_properties(farm_slurm_array PROPERTIES LABELS farm TIMEOUT 600 RUN_SERIAL TRUE
                     ENVIRONMENT "${AG_TEST_ENV}")
# ---- the sample viewer, under Xvfb (tests/viewer) -----------------------------------
add_subdirectory(viewer)

# ---- the library's layers: no include points up (cmake/check_layers.cmake) ----------------
add_test(NAME layers COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
                             -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)

# ---- perceptual metrics against npm's colorjs.io and ssim.js (tests/metrics) -------------
# `ctest -L metrics_node`; needs node and npm, and the npm registry the first time (the
# pinned packages stay in build/npm-oracle). It fails, never skips, when npm cannot install.
add_executable(afterglow_metrics_oracle metrics/check_oracle.cpp)
target_compile_options(afterglow_metrics_oracle PRIVATE ${AG_WARNINGS})
target_link_libraries(afterglow_metrics_oracle PRIVATE afterglow::core)
add_test(NAME metrics_node
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/metrics/run_oracle.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR} $<TARGET_FILE:afterglow_metrics_oracle>)
set_tests_properties(metrics_node PROPERTIES LABELS metrics_node TIMEOUT 300)
