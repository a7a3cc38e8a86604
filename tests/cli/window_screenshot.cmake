# Opens penumbra-view --window under Xvfb, captures the window from the X server after a few
# frames, renders the same view headless, and compares the two (tolerance: 2/255 per channel,
# at most 0.1% of pixels above it: the swapchain's sRGB encode against the tools' table).
execute_process(COMMAND xvfb-run -a -s "-screen 0 1280x1024x24" ${VIEW} ${SCENE} --window --validate --frames 4
                        --width 480 --height 270 --screenshot ${OUT}/window_${SCENE}.png
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "window run failed (${rc}): ${err}")
endif()
execute_process(COMMAND ${VIEW} ${SCENE} --width 480 --height 270 --out ${OUT}/window_${SCENE}_headless.png
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "headless run failed (${rc}): ${err}")
endif()
execute_process(COMMAND ${DIFF} ${OUT}/window_${SCENE}.png ${OUT}/window_${SCENE}_headless.png --tolerance 2
                        --max-fraction 0.001 --diff ${OUT}/window_${SCENE}_diff.png
                RESULT_VARIABLE rc OUTPUT_VARIABLE out)
message(STATUS "${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "window and headless renders differ")
endif()
