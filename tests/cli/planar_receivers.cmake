# Planar shadows on a glTF file that marks no receiver (issue 17, docs/planar-shadows.md
# "Receivers without marking"):
#   - own_floor.glb (a floor under a caster): the viewer finds the floor (stats: from "found",
#     instances [0]) and its planar shadows match the ray-cast reference (--check: mismatch below
#     1% of judged pixels; with no receiver the whole shadow would be missed: about 9% here);
#   - good.glb (a lone quad, nothing to cast onto it): a warning that no planar shadow is drawn,
#     and stats from "none".
# VIEW: penumbra-view; DIR: the bad-inputs corpus; OUT: a scratch directory.
file(MAKE_DIRECTORY ${OUT})
file(REMOVE ${OUT}/own_floor.json ${OUT}/lone_quad.json)
execute_process(COMMAND ${VIEW} ${DIR}/own_floor.glb --technique planar --check --width 320 --height 180
                        --stats ${OUT}/own_floor.json --out ${OUT}/own_floor.png
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "own_floor: exit ${rc}\n${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "penumbra-view failed on own_floor.glb (${rc})")
endif()
file(READ ${OUT}/own_floor.json stats)
string(JSON from GET "${stats}" planar_receivers from)
string(JSON count LENGTH "${stats}" planar_receivers instances)
string(JSON first GET "${stats}" planar_receivers instances 0)
if(NOT from STREQUAL "found" OR NOT count EQUAL 1 OR NOT first EQUAL 0)
  message(FATAL_ERROR "own_floor: receivers from '${from}', ${count} instance(s), first ${first}: expected the floor (instance 0) found")
endif()
if(NOT out MATCHES "mismatch ([0-9.]+)%")
  message(FATAL_ERROR "own_floor: no --check figures on stdout")
endif()
set(mismatch ${CMAKE_MATCH_1})
if(mismatch GREATER_EQUAL 1.0)
  message(FATAL_ERROR "own_floor: planar shadows on the found floor mismatch ${mismatch}% of judged pixels (>= 1%)")
endif()
if(NOT out MATCHES "shadowed ([0-9]+)" OR CMAKE_MATCH_1 LESS 200)
  message(FATAL_ERROR "own_floor: fewer than 200 shadowed pixels in view: the check proves nothing")
endif()

execute_process(COMMAND ${VIEW} ${DIR}/good.glb --technique planar --width 320 --height 180 --stats ${OUT}/lone_quad.json
                        --out ${OUT}/lone_quad.png
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "lone quad: exit ${rc}\n${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "penumbra-view failed on good.glb (${rc})")
endif()
string(FIND "${err}" "marks no receiver" at)
if(at EQUAL -1)
  message(FATAL_ERROR "good.glb: no warning that planar shadows found no receiver")
endif()
file(READ ${OUT}/lone_quad.json stats)
string(JSON from GET "${stats}" planar_receivers from)
if(NOT from STREQUAL "none")
  message(FATAL_ERROR "good.glb: receivers from '${from}', expected none")
endif()
