# penumbra-dump on a directional (cascades), a spot and a point light; every file must pass
# Debian's exrheader and exrinfo.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
foreach(scene default spotsoft pointroom)
  file(MAKE_DIRECTORY ${OUT}/${scene})
  execute_process(COMMAND ${DUMP} ${scene} --out ${OUT}/${scene} --shadow-res 256 --cascades 3 --png --validate
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "penumbra-dump ${scene} failed (${rc}): ${err}")
  endif()
  foreach(tool exrheader exrinfo)
    execute_process(COMMAND ${tool} ${OUT}/${scene}/light0.exr RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "${tool} rejects ${scene}/light0.exr (${rc}): ${err}")
    endif()
  endforeach()
endforeach()
