# Tools and their shared helpers (offscreen rendering, scene input, PNG/EXR/JSON output, argument
# parsing).
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
find_package(OpenEXR REQUIRED CONFIG)
find_package(nlohmann_json REQUIRED CONFIG)

add_library(penumbra_toolkit STATIC common/offscreen.cpp common/image_io.cpp common/args.cpp common/exr_io.cpp
            common/aov_io.cpp common/scene_input.cpp)
target_include_directories(penumbra_toolkit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(penumbra_toolkit PUBLIC penumbra::standalone penumbra::gltf OpenEXR::OpenEXR
                      PRIVATE PkgConfig::STB nlohmann_json::nlohmann_json)
penumbra_set_warnings(penumbra_toolkit)

add_executable(penumbra-view view/main.cpp)
target_link_libraries(penumbra-view PRIVATE penumbra_toolkit)
penumbra_set_warnings(penumbra-view)
install(TARGETS penumbra-view RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
