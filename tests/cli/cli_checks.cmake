# SPDX-License-Identifier: MIT
# Checks across the tools, run by CTest as `cmake -DCASE=... -P cli_checks.cmake`; WORK is the
# case's own directory (recreated here).

file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
include(${CMAKE_CURRENT_LIST_DIR}/../support/cli_smoke_helpers.cmake)

if(CASE STREQUAL "outputs")
  # Fail before the work: an output in a missing directory, or two outputs that are one file,
  # is refused at once, not after the render or the tone mapping (issue #20). The render below
  # would take hours; the test's timeout bounds it.
  set(GRACE "${DATA}/hdr/grace.hdr")
  set(TOOL "${RENDER}")
  string(TIMESTAMP t0 "%s")
  run(EXPECT_RC 2 ARGS --scene milk-glass --spp 100000 --size 2000x2000 -o nodir/a.exr)
  expect_contains("${ERR}" "nodir/a.exr: directory 'nodir' does not exist")
  run(EXPECT_RC 1 ARGS --combine "${GRACE}" -o "${GRACE}")
  expect_contains("${ERR}" "output would overwrite an input file")
  string(TIMESTAMP t1 "%s")
  math(EXPR seconds "${t1} - ${t0}")
  if(seconds GREATER 60)
    message(FATAL_ERROR "hdr-render took ${seconds} s to refuse an unwritable output")
  endif()
  set(TOOL "${TONEMAP}")
  run(EXPECT_RC 2 ARGS "${GRACE}" -o nodir/x.png)
  expect_contains("${ERR}" "nodir/x.png: directory 'nodir' does not exist")
  run(EXPECT_RC 1 ARGS "${GRACE}" -o x.png --histogram-out ./x.png)
  expect_contains("${ERR}" "-o and --histogram-out name the same file")
  run(EXPECT_RC 2 ARGS "${GRACE}" -o x.png --histogram-out nodir/h.png)
  expect_dir_holds()

elseif(CASE STREQUAL "readme")
  # README.md's install step (cmake --install build --prefix ...), then the commands of the
  # fenced block after the "tested by tests/cli" marker, each verbatim through sh, with the
  # installed bin/ first on PATH, in a directory holding the checkout's samples/ (the block's
  # commands name samples/data/...), each expected to exit 0.
  file(READ "${README}" text)
  expect_contains("${text}" "cmake --install build --prefix")
  # Where the README says the tools are without installing: build/apps/.
  expect_contains("${text}" "build/apps/")
  if(NOT TOOL_DIR STREQUAL "${BUILD}/apps")
    message(FATAL_ERROR "the tools are in ${TOOL_DIR}, the README says build/apps/")
  endif()
  set(prefix "${WORK}/prefix")
  execute_process(COMMAND "${CMAKE_COMMAND}" --install "${BUILD}" --prefix "${prefix}"
                  RESULT_VARIABLE rc OUTPUT_QUIET)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "cmake --install failed (${rc})")
  endif()
  foreach(tool hdr-merge hdr-convert tone-map mie-props hdr-render)
    expect_exists("${prefix}/bin/${tool}")
  endforeach()
  file(CREATE_LINK "${SOURCE}/samples" "${WORK}/samples" SYMBOLIC)

  set(marker "<!-- tested by tests/cli (cli.readme)")
  string(FIND "${text}" "${marker}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "README.md has no '${marker}' block")
  endif()
  string(SUBSTRING "${text}" ${at} -1 rest)
  string(FIND "${rest}" "```sh\n" open)
  math(EXPR open "${open} + 6")
  string(SUBSTRING "${rest}" ${open} -1 rest)
  string(FIND "${rest}" "```" close)
  string(SUBSTRING "${rest}" 0 ${close} block)
  string(REPLACE "\n" ";" lines "${block}")
  set(count 0)
  foreach(line IN LISTS lines)
    string(STRIP "${line}" line)
    if(line STREQUAL "" OR line MATCHES "^#")
      continue()
    endif()
    math(EXPR count "${count} + 1")
    execute_process(
      COMMAND "${CMAKE_COMMAND}" -E env "PATH=${prefix}/bin:$ENV{PATH}" sh -c "${line}"
      WORKING_DIRECTORY "${WORK}"
      RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
    message(STATUS "$ ${line}  -> ${rc}\n${out}${err}")
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "README command failed (exit ${rc}): ${line}")
    endif()
  endforeach()
  if(count LESS 8)
    message(FATAL_ERROR "only ${count} commands in the tested README block")
  endif()
  # What the block says it makes.
  foreach(f scene.hdr scene.exr scene.png scene_human.png lower.png milk.exr)
    expect_exists("${WORK}/${f}")
  endforeach()

else()
  message(FATAL_ERROR "unknown CASE ${CASE}")
endif()
