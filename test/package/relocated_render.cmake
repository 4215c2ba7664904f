# package.relocated_render: the installed programs find their data relative to themselves, so
# a copy of the install prefix elsewhere works. The copy's palace_render renders the bundled
# parking lot (no --world), and its record must name the copy's own share/palace: a fallback
# to the source tree, or to the original prefix, fails the test.
#   cmake -DPREFIX=<installed> -DMOVED=<copy> -DBINDIR=bin -DDATADIR=share/palace -P this
foreach(var PREFIX MOVED BINDIR DATADIR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "${var} is not set")
  endif()
endforeach()
file(REMOVE_RECURSE "${MOVED}")
file(MAKE_DIRECTORY "${MOVED}")
file(COPY "${PREFIX}/" DESTINATION "${MOVED}/prefix")
set(render "${MOVED}/prefix/${BINDIR}/palace_render")
set(world "${MOVED}/prefix/${DATADIR}/worlds/parking_lot.yaml")
if(NOT EXISTS "${world}")
  message(FATAL_ERROR "the install has no ${DATADIR}/worlds/parking_lot.yaml")
endif()

# Runs the copy's palace_render with PALACE_DATA_DIR as given ("" unsets it).
function(run_render out_rc out_text data_dir)
  if(data_dir STREQUAL "")
    set(env --unset=PALACE_DATA_DIR)
  else()
    set(env PALACE_DATA_DIR=${data_dir})
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} -E env ${env} "${render}" ${ARGN}
    RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
  set(${out_rc} "${rc}" PARENT_SCOPE)
  set(${out_text} "${stdout}${stderr}" PARENT_SCOPE)
endfunction()

run_render(rc text "" --version)
if(NOT rc EQUAL 0 OR NOT text MATCHES "^palace_render \\(palace ")
  message(FATAL_ERROR "palace_render --version: exit ${rc}:\n${text}")
endif()
run_render(rc text "" --help)
if(NOT rc EQUAL 0 OR NOT text MATCHES "usage: palace_render")
  message(FATAL_ERROR "palace_render --help: exit ${rc}:\n${text}")
endif()

# The default render, from the copy's own data.
run_render(rc text "" --preview-scale 0.25 -o "${MOVED}/render")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the moved palace_render failed (exit ${rc}):\n${text}")
endif()
string(FIND "${text}" "\"world\": \"${world}\"" at)
if(at EQUAL -1)
  message(FATAL_ERROR "the moved palace_render did not read ${world}:\n${text}")
endif()
foreach(file left.png right.png range.pfm)
  if(NOT EXISTS "${MOVED}/render/${file}")
    message(FATAL_ERROR "the moved palace_render wrote no ${file}")
  endif()
endforeach()

# A PALACE_DATA_DIR that is no folder is an error naming it, not a quiet fallback.
run_render(rc text "${MOVED}/absent" -o "${MOVED}/render_absent")
if(rc EQUAL 0 OR NOT text MATCHES "PALACE_DATA_DIR is '${MOVED}/absent'")
  message(FATAL_ERROR "palace_render with PALACE_DATA_DIR=${MOVED}/absent: exit ${rc}:\n${text}")
endif()
message(STATUS "the moved palace_render read ${world}")
