# SPDX-License-Identifier: MIT
# The conventions shared by the five tools (issue #20), run by CTest as
# `cmake -DCASE=... -P cli_conventions.cmake`. Inputs: MERGE, CONVERT, TONEMAP, MIE, RENDER (the
# tools), DATA (../shared/data), SAMPLES (samples/data: the demo bracket), WORK (this case's
# own directory, recreated here).

file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
set(TOOL "${MERGE}")
include(${CMAKE_CURRENT_LIST_DIR}/../support/cli_smoke_helpers.cmake)

set(GRACE "${DATA}/hdr/grace.hdr")
set(PROBE "${DATA}/probes/grace_probe.hdr")
set(STACK "${SAMPLES}/stack.txt")
set(ALL_TOOLS "${MERGE}" "${CONVERT}" "${TONEMAP}" "${MIE}" "${RENDER}")

if(CASE STREQUAL "typos")
  # A mistyped flag is named, with the flag that was meant; exit 1 (usage) on every tool.
  foreach(tool ${ALL_TOOLS})
    run(EXPECT_RC 1 PROGRAM "${tool}" ARGS --treads 2)
    expect_contains("${ERR}" "error: unknown option --treads; did you mean --threads?")
  endforeach()
  run(EXPECT_RC 1 PROGRAM "${TONEMAP}" ARGS "${GRACE}" -o x.png --exposre 1)
  expect_contains("${ERR}" "unknown option --exposre; did you mean --exposure?")
  run(EXPECT_RC 1 PROGRAM "${RENDER}" ARGS --scene sphere --seeed 4 -o x.exr)
  expect_contains("${ERR}" "unknown option --seeed; did you mean --seed?")
  expect_dir_holds()

elseif(CASE STREQUAL "common_flags")
  # -q/--quiet and --threads on every tool, with one help text; --threads -1 refused alike.
  foreach(tool ${ALL_TOOLS})
    run(EXPECT_RC 0 PROGRAM "${tool}" ARGS --help)
    expect_contains("${OUT}" "-q,--quiet")
    expect_contains("${OUT}" "--threads INT:NONNEGATIVE")
    expect_contains("${OUT}" "capped at the hardware")
    run(EXPECT_RC 1 PROGRAM "${tool}" ARGS --threads -1)
    expect_contains("${ERR}" "error: --threads: must be >= 0, got -1")
  endforeach()
  # -q silences progress and notes: nothing on stderr.
  run(EXPECT_RC 0 PROGRAM "${MIE}" ARGS --medium water -q --threads 1 --json)
  expect_contains("${OUT}" "\"medium\": \"water\"")
  if(NOT ERR STREQUAL "")
    message(FATAL_ERROR "-q printed: ${ERR}")
  endif()
  run(EXPECT_RC 0 PROGRAM "${CONVERT}" ARGS "${PROBE}" ll.exr --to-latlong --probe-width 200 -q)
  if(NOT ERR STREQUAL "")
    message(FATAL_ERROR "-q printed: ${ERR}")
  endif()
  # One progress style: "<tool>: <what> N%" (not a TTY here: a line per quarter).
  run(EXPECT_RC 0 PROGRAM "${CONVERT}" ARGS "${PROBE}" ll2.exr --to-latlong --probe-width 200)
  expect_contains("${ERR}" "hdr-convert: re-projecting 0%")
  expect_contains("${ERR}" "hdr-convert: re-projecting 100%")
  run(EXPECT_RC 0 PROGRAM "${RENDER}" ARGS --scene sphere --medium hg --size 8x8 --spp 1 -o r.exr)
  expect_contains("${ERR}" "hdr-render: rendering 100%")
  run(EXPECT_RC 0 PROGRAM "${TONEMAP}" ARGS "${GRACE}" -o g.png)
  expect_contains("${ERR}" "tone-map: mapping 100%")
  run(EXPECT_RC 0 PROGRAM "${MERGE}" ARGS --stack "${STACK}" --linear -o m.exr)
  expect_contains("${ERR}" "hdr-merge: merging 100%")

elseif(CASE STREQUAL "thread_cap")
  # More threads than cores: capped, one note, no raw oneTBB warning, no hang (the test has a
  # timeout; hdr-merge --threads 100000 used to run for minutes).
  run(EXPECT_RC 0 PROGRAM "${MERGE}" ARGS --stack "${STACK}" --linear --threads 100000 -o m.exr)
  expect_contains("${ERR}" "hdr-merge: note: --threads 100000 capped at the")
  expect_not_contains("${ERR}" "TBB Warning")
  run(EXPECT_RC 0 PROGRAM "${RENDER}" ARGS --scene sphere --medium hg --size 8x8 --spp 1
      --threads 100000 -o r.exr)
  expect_contains("${ERR}" "hdr-render: note: --threads 100000 capped at the")
  expect_not_contains("${ERR}" "TBB Warning")
  expect_not_contains("${ERR}" "on 100000 threads")
  run(EXPECT_RC 0 PROGRAM "${TONEMAP}" ARGS "${GRACE}" -o g.png --threads 100000)
  expect_contains("${ERR}" "tone-map: note: --threads 100000 capped at the")
  expect_not_contains("${ERR}" "TBB Warning")
  run(EXPECT_RC 0 PROGRAM "${MIE}" ARGS --medium water --threads 100000)
  expect_contains("${ERR}" "mie-props: note: --threads 100000 capped at the")
  run(EXPECT_RC 0 PROGRAM "${CONVERT}" ARGS "${PROBE}" ll.exr --to-latlong --probe-width 200
      --threads 100000)
  expect_contains("${ERR}" "hdr-convert: note: --threads 100000 capped at the")
  # -q also silences the note.
  run(EXPECT_RC 0 PROGRAM "${TONEMAP}" ARGS "${GRACE}" -o g2.png --threads 100000 -q)
  expect_not_contains("${ERR}" "capped")

elseif(CASE STREQUAL "range_messages")
  # Readable limits: no "Value 0 not in range 0.000000 to 1797693134862315708...".
  run(EXPECT_RC 1 PROGRAM "${MERGE}" ARGS --stack "${STACK}" --samples 0 -o m.exr)
  expect_contains("${ERR}" "hdr-merge: error: --samples: must be > 0, got 0")
  run(EXPECT_RC 1 PROGRAM "${MERGE}" ARGS --stack "${STACK}" --lambda -1 -o m.exr)
  expect_contains("${ERR}" "hdr-merge: error: --lambda: must be >= 0, got -1")
  run(EXPECT_RC 1 PROGRAM "${TONEMAP}" ARGS "${GRACE}" -o x.png --fov abc)
  expect_contains("${ERR}" "tone-map: error: --fov: 'abc' is not a number")
  run(EXPECT_RC 1 PROGRAM "${CONVERT}" ARGS "${PROBE}" x.exr --to-latlong --probe-width 1.5)
  expect_contains("${ERR}" "hdr-convert: error: --probe-width: '1.5' is not an integer")
  foreach(text "${ERR}")
    expect_not_contains("${text}" "0.000000")
    expect_not_contains("${text}" "179769313")
  endforeach()
  expect_dir_holds()

elseif(CASE STREQUAL "bad_extension")
  # A bad output extension is a usage error (exit 1) on every tool that writes.
  run(EXPECT_RC 1 PROGRAM "${MERGE}" ARGS --stack "${STACK}" --linear -o x.bmp)
  expect_contains("${ERR}" "x.bmp")
  run(EXPECT_RC 1 PROGRAM "${CONVERT}" ARGS "${GRACE}" x.bmp)
  expect_contains("${ERR}" "x.bmp")
  run(EXPECT_RC 1 PROGRAM "${TONEMAP}" ARGS "${GRACE}" -o x.bmp)
  expect_contains("${ERR}" "x.bmp")
  run(EXPECT_RC 1 PROGRAM "${RENDER}" ARGS --scene sphere --medium hg --size 8x8 --spp 1
      -o x.bmp)
  expect_contains("${ERR}" "x.bmp")
  run(EXPECT_RC 1 PROGRAM "${RENDER}" ARGS --scene sphere --medium hg --size 8x8 --spp 1
      -o x.png)
  expect_contains("${ERR}" "x.png")
  expect_dir_holds()

elseif(CASE STREQUAL "merge_flags")
  # Flags of response recovery are refused when no response is recovered.
  run(EXPECT_RC 1 ARGS --stack "${STACK}" --linear --samples 100 -o m.exr)
  expect_contains("${ERR}" "--samples does not apply with --linear")
  run(EXPECT_RC 1 ARGS --stack "${STACK}" --linear --lambda 5 --no-refine -o m.exr)
  expect_contains("${ERR}" "--lambda and --no-refine do not apply with --linear")
  run(EXPECT_RC 1 ARGS --stack "${STACK}" --response-in r.csv --no-refine -o m.exr)
  expect_contains("${ERR}" "--no-refine does not apply with --response-in")
  # The same frame twice (with two times) is refused, however it is spelled.
  foreach(i 0 1 2)
    file(COPY "${SAMPLES}/bracket_${i}.jpg" DESTINATION "${WORK}")
  endforeach()
  run(EXPECT_RC 1 ARGS bracket_0.jpg bracket_1.jpg bracket_0.jpg --times 1/1024,1/256,1/64
      --linear -o m.exr)
  expect_contains("${ERR}" "bracket_0.jpg: given twice in the stack's frames (positions 1 and 3)")
  run(EXPECT_RC 1 ARGS bracket_0.jpg bracket_1.jpg ./bracket_1.jpg --times 1/1024,1/256,1/64
      --linear -o m.exr)
  expect_contains("${ERR}" "bracket_1.jpg: given twice (also as ./bracket_1.jpg)")
  file(WRITE "${WORK}/dup.txt" "bracket_0.jpg 1/1024\nbracket_1.jpg 1/256\nbracket_0.jpg 1/64\n")
  run(EXPECT_RC 1 ARGS --stack dup.txt --linear -o m.exr)
  expect_contains("${ERR}" "given twice")
  expect_dir_holds(bracket_0.jpg bracket_1.jpg bracket_2.jpg dup.txt)
  # Distinct frames still merge.
  run(EXPECT_RC 0 ARGS bracket_0.jpg bracket_1.jpg bracket_2.jpg --times 1/1024,1/256,1/64
      --linear -q -o m.exr)
  expect_exists("${WORK}/m.exr")

elseif(CASE STREQUAL "convert_flags")
  # --probe-width acts only with a re-projection, within bounds, with the figure on refusal.
  run(EXPECT_RC 1 PROGRAM "${CONVERT}" ARGS "${PROBE}" a.exr --probe-width 500)
  expect_contains("${ERR}" "--probe-width does not apply without --to-latlong or --to-angular")
  run(EXPECT_RC 1 PROGRAM "${CONVERT}" ARGS "${PROBE}" a.exr --to-latlong --probe-width -5)
  expect_contains("${ERR}" "--probe-width: must be >= 0, got -5")
  run(EXPECT_RC 1 PROGRAM "${CONVERT}" ARGS "${PROBE}" a.exr --to-latlong --probe-width 40000)
  expect_contains("${ERR}" "40000 x 20000 lat-long map, 9.6 GB")
  expect_contains("${ERR}" "at most 8000")
  expect_dir_holds()
  # The bound on a small probe (64 x 64 angular: lat-long up to 4 x 128 = 512 wide).
  run(EXPECT_RC 0 PROGRAM "${CONVERT}" ARGS "${PROBE}" small.hdr --to-angular --probe-width 64 -q)
  run(EXPECT_RC 1 PROGRAM "${CONVERT}" ARGS small.hdr a.exr --to-latlong --probe-width 514)
  expect_contains("${ERR}" "at most 512 for this 64 x 64 probe")
  run(EXPECT_RC 0 PROGRAM "${CONVERT}" ARGS small.hdr a.exr --to-latlong --probe-width 512 -q)
  expect_dir_holds(small.hdr a.exr)

else()
  message(FATAL_ERROR "unknown CASE ${CASE}")
endif()
