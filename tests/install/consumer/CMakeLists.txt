# A user's project embedding isd: nothing but find_package and the exported targets.
cmake_minimum_required(VERSION 3.25)
project(isd_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(isd ${ISD_EXPECTED_VERSION} CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE isd::sim isd::synth isd::loader isd::realise)
