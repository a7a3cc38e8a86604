# The animated built-in scene in the window under Xvfb: --frames N steps its time by 1/--fps a
# frame, as the headless --frames N does, so the window's last frame (captured from the X server)
# matches the headless render of the same frames (tolerance 2/255 per channel, at most 0.1% of
# pixels above it, as window_screenshot.cmake).
set(args animated --time 0.5 --fps 30 --frames 4 --width 480 --height 270)
execute_process(COMMAND xvfb-run -a -s "-screen 0 1280x1024x24" ${VIEW} ${args} --window --validate
                        --screenshot ${OUT}/window_animated.png
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "window run failed (${rc}): ${err}")
endif()
execute_process(COMMAND ${VIEW} ${args} --out ${OUT}/window_animated_headless.png
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "headless run failed (${rc}): ${err}")
endif()
string(FIND "${out}" "frame 3 t=0.6000 s" at)
if(at EQUAL -1)
  message(FATAL_ERROR "the headless run's last frame is not at t = 0.6 s:\n${out}")
endif()
execute_process(COMMAND ${DIFF} ${OUT}/window_animated.png ${OUT}/window_animated_headless.png --tolerance 2
                        --max-fraction 0.001 --diff ${OUT}/window_animated_diff.png
                RESULT_VARIABLE rc OUTPUT_VARIABLE out)
message(STATUS "${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "window and headless renders of the animated scene differ")
endif()
