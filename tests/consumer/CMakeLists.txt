# A host project that uses an installed Penumbra through find_package(penumbra CONFIG).
cmake_minimum_required(VERSION 3.25)
project(penumbra_consumer LANGUAGES CXX)
find_package(penumbra 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE penumbra::penumbra)
