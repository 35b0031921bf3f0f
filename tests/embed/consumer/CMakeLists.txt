# Another project that embeds afterglow from source (tests/embed/add_subdirectory.sh).
cmake_minimum_required(VERSION 3.25)
project(afterglow_consumer LANGUAGES CXX)
add_subdirectory(${AFTERGLOW_SOURCE} afterglow)
add_subdirectory(${AFTERGLOW_SOURCE}/samples/embed embed)
