# A legal output name of 254 bytes (NAME_MAX is 255) is written: the temporary beside it has a
# short name of its own, so it never pushes the name past the limit. The directory then holds that
# file and nothing else.
file(REMOVE_RECURSE "${OUT}")
file(MAKE_DIRECTORY "${OUT}")
string(REPEAT "n" 250 stem)
set(name "${stem}.png")
execute_process(COMMAND ${VIEW} default --width 32 --height 32 --out "${OUT}/${name}" RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "penumbra-view failed (${rc}): ${err}")
endif()
file(GLOB entries LIST_DIRECTORIES true RELATIVE "${OUT}" "${OUT}/*" "${OUT}/.*")
if(NOT entries STREQUAL name)
  message(FATAL_ERROR "expected only the 254-byte file, found: ${entries}")
endif()
