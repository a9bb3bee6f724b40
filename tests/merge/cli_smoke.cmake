# SPDX-License-Identifier: MIT
# CLI smoke tests for hdr-merge, run by CTest as `cmake -DCASE=... -P cli_smoke.cmake`.
# Inputs: TOOL (hdr-merge), DATA (../shared/data), SAMPLES (samples/data: the bundled demo
# bracket, 6 JPEGs 480x320 with stack.txt), WORK (this case's own directory, recreated here).

file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
set(STACK "${SAMPLES}/stack.txt")
set(B0 "${SAMPLES}/bracket_0.jpg")
set(B1 "${SAMPLES}/bracket_1.jpg")
set(B2 "${SAMPLES}/bracket_2.jpg")
set(CANON "${DATA}/stacks/canon_s45")

include(${CMAKE_CURRENT_LIST_DIR}/../support/cli_smoke_helpers.cmake)

if(CASE STREQUAL "help")
  run(EXPECT_RC 0 ARGS --help)
  foreach(p "--stack" "--times" "--response-out" "--response-in" "--linear" "--weight"
            "--samples" "--lambda" "--align" "--plot" "--weights-out" "--threads" "--quiet"
            "--no-refine" "--equal-frame-weights" "--mean"
            "--manifest" "--shard" "=hat" "=arithmetic" "POSITIVE=" "NONNEGATIVE=" "every N-th"
            "sbatch" "parallel -S")
    expect_contains("${OUT}" "${p}")
  endforeach()
  run(EXPECT_RC 0 ARGS --version)
  expect_contains("${OUT}" "hdr-merge")

elseif(CASE STREQUAL "linear")
  run(EXPECT_RC 0 ARGS --stack "${STACK}" --linear --quiet -o out.hdr)
  run(EXPECT_RC 0 ARGS "${B0}" "${B1}" "${B2}" --times 1/1024,1/256,0.015625 --linear
      --weight gaussian --weights-out conf.exr -o out.pfm)
  expect_dir_holds(out.hdr out.pfm conf.exr)

elseif(CASE STREQUAL "recover")
  run(EXPECT_RC 0 ARGS --stack "${STACK}" --samples 500 --response-out r.csv --plot r.png
      --weights-out w.exr -o out.exr)
  expect_contains("${ERR}" "merged 6 frames")
  expect_contains("${ERR}" "re-exposed map")  # refined, or kept as given
  expect_dir_holds(out.exr r.csv r.png w.exr)
  run(EXPECT_RC 0 ARGS --stack "${STACK}" --no-refine -o plain.exr)
  expect_not_contains("${ERR}" "re-exposed map")
  expect_exists("${WORK}/plain.exr")
  run(EXPECT_RC 0 ARGS --stack "${STACK}" --response-in r.csv --threads 1 -o again.hdr)
  expect_not_contains("${ERR}" "re-exposed map")
  expect_exists("${WORK}/again.hdr")

elseif(CASE STREQUAL "exif_align")
  # Canon S45: times from EXIF (ISO only in the Canon maker note); alignment on.
  run(EXPECT_RC 0 ARGS "${CANON}/img05.jpg" "${CANON}/img06.jpg" "${CANON}/img07.jpg"
      --align --linear -o canon.hdr)
  expect_contains("${ERR}" "img05.jpg: shift (0, 0)")
  expect_dir_holds(canon.hdr)

elseif(CASE STREQUAL "bad_input")
  # Each: non-zero exit, a message naming the culprit, and nothing written.
  run(EXPECT_RC 2 ARGS "${B0}" --times 0.1 --linear -o out.hdr)
  expect_contains("${ERR}" "bracket_0.jpg")
  run(EXPECT_RC 2 ARGS "${B0}" "${CANON}/img01.jpg" --times 1,2 --linear -o out.hdr)
  expect_contains("${ERR}" "img01.jpg: 1024x768, but")
  run(EXPECT_RC 2 ARGS "${B0}" "${WORK}/missing.jpg" --times 1,2 --linear -o out.hdr)
  expect_contains("${ERR}" "missing.jpg")
  run(EXPECT_RC 2 ARGS "${B0}" "${B1}" --times 1/4,0.25 --linear -o out.hdr)
  expect_contains("${ERR}" "bracket_1.jpg: same exposure value")
  run(EXPECT_RC 2 ARGS "${DATA}/stacks/memorial/memorial0061.png"
      "${DATA}/stacks/memorial/memorial0062.png" -o out.hdr)
  expect_contains("${ERR}" "memorial0061.png: no exposure time")
  file(WRITE "${WORK}/short.csv" "z,r,g,b\n0,0,0,0\n1,1,1,1\n")
  run(EXPECT_RC 2 ARGS --stack "${STACK}" --response-in "${WORK}/short.csv" -o out.hdr)
  expect_contains("${ERR}" "short.csv")
  file(WRITE "${WORK}/bad.txt" "a.jpg 1/250\nb.jpg fast\n")
  run(EXPECT_RC 2 ARGS --stack "${WORK}/bad.txt" --linear -o out.hdr)
  expect_contains("${ERR}" "bad.txt:2:")
  file(REMOVE "${WORK}/short.csv" "${WORK}/bad.txt")
  expect_dir_holds()

elseif(CASE STREQUAL "overwrite")
  configure_file("${B0}" "${WORK}/a.jpg" COPYONLY)
  configure_file("${B1}" "${WORK}/b.jpg" COPYONLY)
  file(SHA256 "${WORK}/a.jpg" before)
  run(EXPECT_RC 1 ARGS a.jpg b.jpg --times 1,4 --linear -o a.jpg)
  expect_contains("${ERR}" "overwrite an input")
  run(EXPECT_RC 1 ARGS a.jpg b.jpg --times 1,4 --linear --weights-out b.jpg -o out.hdr)
  file(SHA256 "${WORK}/a.jpg" after)
  if(NOT before STREQUAL after)
    message(FATAL_ERROR "an input was modified")
  endif()
  expect_dir_holds(a.jpg b.jpg)

elseif(CASE STREQUAL "usage")
  run(EXPECT_RC 1 ARGS --stack "${STACK}" --linear)
  expect_contains("${ERR}" "-o/--output is required")
  run(EXPECT_RC 1 ARGS --stack "${STACK}" --weight bogus -o out.hdr)
  expect_contains("${ERR}" "valid: hat, triangle, gaussian, uniform")
  run(EXPECT_RC 1 ARGS --stack "${STACK}" --linear -o out.png)
  expect_contains("${ERR}" "not an HDR format")
  run(EXPECT_RC 1 ARGS "${B0}" "${B1}" --times 1 --linear -o out.hdr)
  expect_contains("${ERR}" "1 times for 2 images")
  run(EXPECT_RC 1 ARGS --stack "${STACK}" --linear --shard 0/2 -o out.hdr)
  file(WRITE "${WORK}/m.txt" "x.hdr ${STACK}\n")
  run(EXPECT_RC 1 ARGS --manifest m.txt --shard 2/2 --linear)
  expect_contains("${ERR}" "--shard")
  file(REMOVE "${WORK}/m.txt")
  expect_dir_holds()

elseif(CASE STREQUAL "batch")
  # Three stacks, two machines' worth of shards, then a rerun that resumes.
  file(MAKE_DIRECTORY "${WORK}/out")
  file(WRITE "${WORK}/m.txt"
    "# batch test\n"
    "out/a.hdr ${STACK}\n"
    "out/b.exr ${B0} ${B1} ${B2}\n"
    "out/c.pfm ${STACK}\n")
  # Stack b has no EXIF: it fails, the others still run, the exit code reports it.
  run(EXPECT_RC 0 ARGS --manifest m.txt --shard 0/2 --linear)
  expect_exists("${WORK}/out/a.hdr")
  expect_exists("${WORK}/out/c.pfm")
  if(EXISTS "${WORK}/out/b.exr")
    message(FATAL_ERROR "shard 0/2 must not touch line 2")
  endif()
  run(EXPECT_RC 2 ARGS --manifest m.txt --shard 1/2 --linear)
  expect_contains("${ERR}" "m.txt:3")
  expect_contains("${ERR}" "bracket_0.jpg: no exposure time")
  file(WRITE "${WORK}/m.txt"
    "out/a.hdr ${STACK}\n"
    "out/b.exr ${STACK}\n"
    "out/c.pfm ${STACK}\n")
  run(EXPECT_RC 0 ARGS --manifest m.txt --linear)
  expect_contains("${ERR}" "1 done, 2 skipped")
  expect_exists("${WORK}/out/b.exr")

else()
  message(FATAL_ERROR "unknown case ${CASE}")
endif()
