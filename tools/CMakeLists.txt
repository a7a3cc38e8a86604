# Tools and their shared helpers (offscreen rendering, PNG output, argument parsing).
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

add_library(penumbra_toolkit STATIC common/offscreen.cpp common/image_io.cpp common/args.cpp)
target_include_directories(penumbra_toolkit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(penumbra_toolkit PUBLIC penumbra::standalone PRIVATE PkgConfig::STB)
penumbra_set_warnings(penumbra_toolkit)

add_executable(penumbra-view view/main.cpp)
target_link_libraries(penumbra-view PRIVATE penumbra_toolkit)
penumbra_set_warnings(penumbra-view)
install(TARGETS penumbra-view RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
