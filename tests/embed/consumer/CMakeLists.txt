# Another project that embeds afterglow from source (tests/embed/add_subdirectory.sh).
cmake_minimum_required(VERSION 3.25)
project(afterglow_consumer LANGUAGES CXX)
# AFTERGLOW_BINARY: where afterglow's targets are built (the test puts it beside afterglow's
# own build so a compiler cache finds the same relative paths); default: below this build.
if(NOT AFTERGLOW_BINARY)
  set(AFTERGLOW_BINARY afterglow)
endif()
add_subdirectory(${AFTERGLOW_SOURCE} ${AFTERGLOW_BINARY})
add_subdirectory(${AFTERGLOW_SOURCE}/samples/embed embed)
