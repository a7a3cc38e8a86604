# penumbra-view --renderdoc-capture under RenderDoc, both ways docs/debugging.md gives: launched by
# `renderdoccmd capture`, and with RenderDoc's Vulkan layer enabled by ENABLE_VULKAN_RENDERDOC_CAPTURE=1.
# Each run writes the frame's PNG, its render graph (--graph-dot: the passes it executed) and the
# capture, with validation on; renderdoc_check.py then opens and replays each capture and checks
# the device's Vulkan path and that every pass appears by its debug label.
# -D VIEW, RENDERDOCCMD, PYTHON (one that imports renderdoc), CHECK (renderdoc_check.py), OUT,
# EXPECT_API (the Vulkan path RenderDoc gives lavapipe: 1.2 with RenderDoc 1.24).
# Prints RENDERDOC_LABELS_ABSENT (the test's SKIP_REGULAR_EXPRESSION) when every check passed but
# the captures hold no debug labels.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
set(view_args default --validate --width 320 --height 180)

function(check_capture name)
  execute_process(COMMAND ${PYTHON} ${CHECK} --capture ${OUT}/${name}.rdc --dot ${OUT}/${name}.dot --expect-api ${EXPECT_API}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "renderdoc_check.py ${name}.rdc (exit ${rc}):\n${out}${err}")
  if(rc EQUAL 77)
    set(labels_absent TRUE PARENT_SCOPE)
  elseif(NOT rc EQUAL 0)
    message(FATAL_ERROR "${name}.rdc: the capture check failed")
  endif()
endfunction()

function(expect_view_ok name out err)
  # renderdoccmd capture -w exits 0 whatever the program did: judge by the program's own output.
  if(NOT out MATCHES "RenderDoc capture: ${OUT}/${name}.rdc")
    message(FATAL_ERROR "${name}: penumbra-view did not report its capture:\n${out}\n${err}")
  endif()
  if(err MATCHES "penumbra-view: |\\[validation\\]")
    message(FATAL_ERROR "${name}: penumbra-view reported a problem:\n${err}")
  endif()
  foreach(f ${name}.rdc ${name}.dot ${name}.png)
    if(NOT EXISTS ${OUT}/${f})
      message(FATAL_ERROR "${name}: ${OUT}/${f} was not written")
    endif()
  endforeach()
  file(GLOB leftovers ${OUT}/.penumbra-*)
  if(leftovers)
    message(FATAL_ERROR "${name}: temporaries left behind: ${leftovers}")
  endif()
endfunction()

# 1. Launched by renderdoccmd (which preloads RenderDoc and enables its layer in the child).
execute_process(COMMAND ${RENDERDOCCMD} capture -w ${VIEW} ${view_args} --out ${OUT}/renderdoccmd.png
                        --graph-dot ${OUT}/renderdoccmd.dot --renderdoc-capture ${OUT}/renderdoccmd.rdc
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "renderdoccmd (exit ${rc}):\n${out}${err}")
expect_view_ok(renderdoccmd "${out}" "${err}")
check_capture(renderdoccmd)

# 2. RenderDoc's layer enabled by the environment: the loader opens RenderDoc with the instance.
execute_process(COMMAND ${CMAKE_COMMAND} -E env ENABLE_VULKAN_RENDERDOC_CAPTURE=1 ${VIEW} ${view_args} --out ${OUT}/layer.png
                        --graph-dot ${OUT}/layer.dot --renderdoc-capture ${OUT}/layer.rdc
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "ENABLE_VULKAN_RENDERDOC_CAPTURE=1 (exit ${rc}):\n${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "penumbra-view under RenderDoc's layer failed (${rc})")
endif()
expect_view_ok(layer "${out}" "${err}")
check_capture(layer)

if(labels_absent)
  message(STATUS "RENDERDOC_LABELS_ABSENT: captures made and replayed, but the render graph labels no passes")
endif()
