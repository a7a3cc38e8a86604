# cmake -DPREFIX=... -DSRC=... -DBIN=... -DGENERATOR=... -P run.cmake
# Configures, builds and runs tests/consumer against the installed package with OpenEXR and
# tinygltf hidden, then checks that asking for a component whose dependency is hidden fails with
# a message that names it.
file(REMOVE_RECURSE ${BIN})
set(hide -DCMAKE_DISABLE_FIND_PACKAGE_OpenEXR=ON -DCMAKE_DISABLE_FIND_PACKAGE_TinyGLTF=ON)
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SRC} -B ${BIN} -G ${GENERATOR} -DCMAKE_PREFIX_PATH=${PREFIX} ${hide}
                RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "configuring the consumer failed")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BIN} RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "building the consumer failed")
endif()
execute_process(COMMAND ${BIN}/consumer RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "running the consumer failed")
endif()

# A component asked for by name needs its dependency.
file(REMOVE_RECURSE ${BIN}-gltf)
file(MAKE_DIRECTORY ${BIN}-gltf)
file(WRITE ${BIN}-gltf/CMakeLists.txt "cmake_minimum_required(VERSION 3.25)\nproject(c LANGUAGES CXX)\nfind_package(penumbra CONFIG REQUIRED COMPONENTS gltf)\n")
execute_process(COMMAND ${CMAKE_COMMAND} -S ${BIN}-gltf -B ${BIN}-gltf/build -G ${GENERATOR} -DCMAKE_PREFIX_PATH=${PREFIX} ${hide}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc)
  message(FATAL_ERROR "find_package(penumbra COMPONENTS gltf) succeeded with tinygltf hidden")
endif()
string(FIND "${out}${err}" "component(s) gltf not found" at)
if(at EQUAL -1)
  message(FATAL_ERROR "the failure does not name the gltf component: ${err}")
endif()
message(STATUS "COMPONENTS gltf with tinygltf hidden fails as it should")
