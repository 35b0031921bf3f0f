# Another project that embeds afterglow from source (tests/embed/add_subdirectory.sh).
cmake_minimum_required(VERSION 3.22)
project(afterglow_consumer LANGUAGES CXX)
# What many projects do: every program of theirs in one bin/ folder. afterglow's own
# programs (none are built by default here) must not land in it.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# AFTERGLOW_BINARY: where afterglow's targets are built (the test puts it beside afterglow's
# own build so a compiler cache finds the same relative paths); default: below this build.
if(NOT AFTERGLOW_BINARY)
  set(AFTERGLOW_BINARY afterglow)
endif()
add_subdirectory(${AFTERGLOW_SOURCE} ${AFTERGLOW_BINARY})
add_subdirectory(${AFTERGLOW_SOURCE}/samples/embed embed)
# Reported for the test: what afterglow's options became under add_subdirectory.
foreach(opt AFTERGLOW_BUILD_VIEWER AFTERGLOW_BUILD_SAMPLES AFTERGLOW_SHADER_CHECK
            AFTERGLOW_BUILD_TOOLS AFTERGLOW_BUILD_TESTS)
  message(STATUS "consumer: ${opt}=${${opt}}")
endforeach()
