# SPDX-License-Identifier: MIT
# CLI smoke tests for hdr-merge, run by CTest as `cmake -DCASE=... -P cli_smoke.cmake`.
# Inputs: TOOL (hdr-merge), CONVERT (hdr-convert, to inspect what was written), DATA
# (../shared/data), SAMPLES (samples/data: the bundled demo bracket, 6 JPEGs 480x320 with
# stack.txt), WORK (this case's own directory, recreated here).

file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
set(STACK "${SAMPLES}/stack.txt")
set(B0 "${SAMPLES}/bracket_0.jpg")
set(B1 "${SAMPLES}/bracket_1.jpg")
set(B2 "${SAMPLES}/bracket_2.jpg")
set(CANON "${DATA}/stacks/canon_s45")
set(NIKON "${DATA}/stacks/nikon_d90_night")

# Fails unless `hdr-convert --info FILE` reports no NaN and no inf in any channel, and leaves
# the info in INFO for more checks.
function(expect_all_finite file)
  run(EXPECT_RC 0 PROGRAM "${CONVERT}" ARGS --info "${file}")
  string(REGEX MATCHALL "\n[RGBY] +[-0-9.e+]+ +[-0-9.e+]+ +[-0-9.e+]+ +[0-9]+ +[0-9]+ +[0-9]+" rows
         "${OUT}")
  list(LENGTH rows n)
  if(n EQUAL 0)
    message(FATAL_ERROR "no channel rows in:\n${OUT}")
  endif()
  foreach(row ${rows})
    if(NOT row MATCHES " 0 +0$")
      message(FATAL_ERROR "${file}: a channel has NaN or inf:${row}")
    endif()
  endforeach()
  set(INFO "${OUT}" PARENT_SCOPE)
endfunction()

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
  # All exposures equal: no range to recover (two frames sharing one are fine: case equal).
  run(EXPECT_RC 2 ARGS "${B0}" "${B1}" --times 1/4,0.25 --linear -o out.hdr)
  expect_contains("${ERR}" "bracket_0.jpg: all 2 frames have the same exposure value")
  # A stack file naming an image that is not there: the stack file's name and line.
  file(WRITE "${WORK}/gone.txt" "# frames\n${B0} 1/4\nnope.jpg 1/2\n")
  run(EXPECT_RC 2 ARGS --stack "${WORK}/gone.txt" --linear -o out.hdr)
  expect_contains("${ERR}" "gone.txt:3: nope.jpg: no such file")
  # A text file named .jpg says it is not a JPEG (it was exiv2's "Failed to read input data").
  file(WRITE "${WORK}/text.jpg" "hello, I am not a photograph\n")
  run(EXPECT_RC 2 ARGS "${B0}" "${WORK}/text.jpg" -o out.hdr)
  expect_contains("${ERR}" "text.jpg: not a JPEG file: a text file (starts 'hello, I am not ')")
  run(EXPECT_RC 2 ARGS "${B0}" "${WORK}/text.jpg" --times 1,2 --linear -o out.hdr)
  expect_contains("${ERR}" "text.jpg: not a JPEG file")
  file(REMOVE "${WORK}/gone.txt" "${WORK}/text.jpg")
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
  run(EXPECT_RC 1 ARGS --stack "${STACK}" --linear --half --float -o out.exr)
  expect_contains("${ERR}" "--half excludes --float")
  run(EXPECT_RC 1 ARGS --stack "${STACK}" --linear --half -o out.hdr)
  expect_contains("${ERR}" "--half applies to .exr outputs only")
  run(EXPECT_RC 1 ARGS "${B0}" "${B0}" --times 1,2 --linear -o out.hdr)
  expect_contains("${ERR}" "bracket_0.jpg: given twice in the stack's frames (positions 1 and 2)")
  run(EXPECT_RC 1 ARGS "${B0}" "${B1}" --times 1 --linear -o out.hdr)
  expect_contains("${ERR}" "1 times for 2 images")
  run(EXPECT_RC 1 ARGS --stack "${STACK}" --linear --shard 0/2 -o out.hdr)
  file(WRITE "${WORK}/m.txt" "x.hdr ${STACK}\n")
  run(EXPECT_RC 1 ARGS --manifest m.txt --shard 2/2 --linear)
  expect_contains("${ERR}" "--shard")
  file(REMOVE "${WORK}/m.txt")
  expect_dir_holds()

elseif(CASE STREQUAL "batch")
  # Three stacks, two machines' worth of shards, then a rerun that resumes. out/ does not
  # exist: batch mode creates it before the first stack (it was "0 done, N failed").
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

elseif(CASE STREQUAL "limits")
  # The Canon S45 with times a tenth of the real ones (issue #20): the map peaks at ~645000,
  # beyond half's 65504. It was written as half with 15 inf pixels; now as float, and said.
  set(times "1.3,1,0.4,0.32,0.1,0.08,0.03,0.025,1/600,1/800,1/3200,1/4000,1/10000")
  file(GLOB frames "${CANON}/img*.jpg")
  run(EXPECT_RC 0 ARGS --times ${times} ${frames} --response-out r.csv -o canon.exr)
  expect_contains("${ERR}" "canon.exr: values up to 6")
  expect_contains("${ERR}" "exceed half's largest finite value, 65504: written as 32-bit float")
  expect_all_finite(canon.exr)
  string(REGEX MATCH "\nR +[-0-9.e+]+ +([0-9.e+]+)" _ "${INFO}")
  if(CMAKE_MATCH_1 LESS 600000)
    message(FATAL_ERROR "the peak was not kept: R max ${CMAKE_MATCH_1}")
  endif()
  # The per-frame table, not the solver's dump (that is --verbose).
  expect_contains("${ERR}" "frame  file")
  expect_contains("${ERR}" "img13.jpg  1/10000 s")
  expect_not_contains("${ERR}" "Parameter tolerance reached")
  # --half: half as asked, clamped to 65504, never inf.
  run(EXPECT_RC 0 ARGS --times ${times} ${frames} --response-in r.csv --half -o half.exr)
  expect_contains("${ERR}" "values beyond half's range (up to 6")
  expect_contains("${ERR}" "clamped to ±65504")
  expect_all_finite(half.exr)
  expect_contains("${INFO}" "65504")
  # RGBE holds it without a word (--float likewise; PFM is plain float).
  run(EXPECT_RC 0 ARGS --times ${times} ${frames} --response-in r.csv -o canon.hdr)
  expect_not_contains("${ERR}" "canon.hdr:")
  expect_all_finite(canon.hdr)

elseif(CASE STREQUAL "outputs")
  # Side outputs that collide with the main one, or that cannot be written, are refused before
  # any work: nothing read, nothing merged (no "merged" line), nothing written.
  foreach(args "--response-out;e.exr;-o;e.exr"
               "--plot;g.exr;-o;g.exr"
               "--weights-out;w.exr;-o;./w.exr"
               "--plot;p.png;--response-out;r.csv;--weights-out;sub/../p.png;-o;out.exr")
    run(EXPECT_RC 1 ARGS --stack "${STACK}" ${args})
    expect_contains("${ERR}" "name the same file")
    expect_not_contains("${ERR}" "merged")
  endforeach()
  run(EXPECT_RC 1 ARGS --stack "${STACK}" --response-out e.exr -o out.exr)
  expect_contains("${ERR}" "--response-out writes CSV text: name it .csv")
  run(EXPECT_RC 1 ARGS --stack "${STACK}" --plot plot -o out.exr)
  expect_contains("${ERR}" "--plot: plot: no file extension")
  run(EXPECT_RC 1 ARGS --stack "${STACK}" --plot plot.bmp -o out.exr)
  expect_contains("${ERR}" "unknown file extension '.bmp'")
  run(EXPECT_RC 2 ARGS --stack "${STACK}" -o nodir/a.exr)
  expect_contains("${ERR}" "nodir/a.exr: directory 'nodir' does not exist")
  expect_not_contains("${ERR}" "frame  file")
  run(EXPECT_RC 2 ARGS --stack "${STACK}" --plot nodir/p.png -o out.exr)
  file(MAKE_DIRECTORY "${WORK}/adir")
  run(EXPECT_RC 2 ARGS --stack "${STACK}" -o adir)
  expect_contains("${ERR}" "is a directory")
  file(REMOVE_RECURSE "${WORK}/adir")
  expect_dir_holds()
  # --plot p.jpg is a JPEG (the plot is an image written by its extension), p.tif a TIFF.
  run(EXPECT_RC 0 ARGS --stack "${STACK}" --linear --plot p.jpg --quiet -o out.hdr)
  file(READ "${WORK}/p.jpg" head LIMIT 3 HEX)
  if(NOT head STREQUAL "ffd8ff")
    message(FATAL_ERROR "p.jpg is not a JPEG (starts ${head})")
  endif()
  run(EXPECT_RC 0 ARGS --stack "${STACK}" --linear --plot p.tif --quiet -o out2.hdr)
  file(READ "${WORK}/p.tif" head LIMIT 4 HEX)
  if(NOT head STREQUAL "49492a00" AND NOT head STREQUAL "4d4d002a")
    message(FATAL_ERROR "p.tif is not a TIFF (starts ${head})")
  endif()

elseif(CASE STREQUAL "equal")
  # The Nikon D90 bracket: 4 s @ ISO 2500 and 2 s @ ISO 5000 share t·ISO/N². Equal exposures
  # are data (they average noise): the stack merges (issue #17/#20; it was refused).
  file(GLOB frames "${NIKON}/*.JPG")
  run(EXPECT_RC 0 ARGS ${frames} -o x.exr)
  expect_contains("${ERR}" "frames 1 and 2 share an exposure value (4): they are averaged")
  expect_contains("${ERR}" "merged 5 frames")
  expect_all_finite(x.exr)
  expect_dir_holds(x.exr)

elseif(CASE STREQUAL "stack_files")
  # The shared stacks' own times.txt (FILE SECONDS F_NUMBER ISO) and a pfstools hdrgen file.
  run(EXPECT_RC 0 ARGS --stack "${CANON}/times.txt" --linear -o canon.hdr)
  expect_contains("${ERR}" "img01.jpg  13 s       2.8     50     13         +0.00")
  run(EXPECT_RC 0 ARGS --stack "${DATA}/stacks/stlouis_arch/times.txt" --linear -o arch.hdr)
  expect_contains("${ERR}" "no ISO in any frame")
  # jpeg2hdrgen output for five Canon frames (1/t, f-number, ISO, ND).
  file(WRITE "${WORK}/canon.hdrgen"
    "${CANON}/img05.jpg 1 2.8 50 0\n"
    "${CANON}/img07.jpg 3.33333 2.8 50 0\n"
    "${CANON}/img09.jpg 60 2.8 50 0\n")
  run(EXPECT_RC 0 ARGS --stack canon.hdrgen --linear -o gen.hdr)
  expect_contains("${ERR}" "img09.jpg  1/60 s     2.8     50")
  file(WRITE "${WORK}/m.txt" "out/a.hdr canon.hdrgen\n")
  run(EXPECT_RC 0 ARGS --manifest m.txt --linear)
  expect_exists("${WORK}/out/a.hdr")

elseif(CASE STREQUAL "verbose")
  run(EXPECT_RC 0 ARGS --stack "${STACK}" --samples 300 --verbose -o v.exr)
  expect_contains("${ERR}" "response: converged")
  run(EXPECT_RC 0 ARGS --stack "${STACK}" --samples 300 -o q.exr)
  expect_not_contains("${ERR}" "response: converged")
  expect_contains("${ERR}" "bracket_5.jpg")  # the table

else()
  message(FATAL_ERROR "unknown case ${CASE}")
endif()
