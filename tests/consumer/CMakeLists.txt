# A host project that uses an installed Penumbra through find_package(penumbra CONFIG), the way an
# engine with its own conventions would: C++20 with -Wall -Wextra -Werror, Vulkan prototypes (it
# calls the loader itself), its own GLM with GLM's default conventions, OpenEXR and tinygltf
# hidden (tests/consumer/run.cmake configures with CMAKE_DISABLE_FIND_PACKAGE_*), and a shader of
# its own compiled against Penumbra's GLSL with penumbra_add_glsl().
cmake_minimum_required(VERSION 3.25)
project(penumbra_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
find_package(Vulkan REQUIRED)
find_package(glm REQUIRED CONFIG)
find_package(penumbra 0.1 CONFIG REQUIRED)
foreach(t penumbra::gltf penumbra::dump)
  if(TARGET ${t})
    message(FATAL_ERROR "${t} was loaded although its dependency is hidden")
  endif()
endforeach()
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE penumbra::penumbra Vulkan::Vulkan glm::glm)
target_compile_options(consumer PRIVATE -Wall -Wextra -Werror)
penumbra_add_glsl(consumer SOURCES host_shadow.frag OUT_SPIRV spirv)
target_compile_definitions(consumer PRIVATE CONSUMER_SPIRV="${spirv}")
