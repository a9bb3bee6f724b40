#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Checks that no measured figure sits in a public header without a pointer (issue #15).

    check_figures.py ROOT          check ROOT/libhdr/include against ROOT/docs/measurements.md
    check_figures.py --self-test   plant one figure per rule in a temporary tree, expect each
                                   to be caught, and a pointed-to one to pass

Measured figures go stale (the project once needed a dozen commits to refresh them), so they
live in docs/measurements.md beside the command that reproduces them; a header keeps the
reasoning and a pointer. The rule, precisely:

A *comment block* is a maximal run of consecutive lines of a header under libhdr/include
whose code part is empty and whose comment starts with `//` (so `///` too); a trailing
`///< ...` after code is a block of its own. A block is split into sentences (at ". ", "! ",
"? " before a capital or a parenthesis). A sentence states a *measured figure* when it matches
one of these cues (case-insensitive; N is a number):

  measured      "measured", "measurement(s)" or "measuring", in a sentence with a digit,
                unless it names outside data or a definition ("measured table/spectrum/
                spectra/values/data", "no/not measured", "measured in");
  time          N with a time unit (ms, s, min, h) and "CPU", "wall", "take(s)", "took" or
                "instead of" in the sentence: a timing;
  factor        "N×" not followed by a digit ("12×", not "3×3"), or "N times faster/slower/
                fewer/more": a speed or cost ratio;
  before/after  "N → N" or "N -> N", or "from N[–N] to N" in a sentence that says error, RMS,
                residual, score or cost: a change we measured;
  result        "changes/falls/fell/drops/pulled back/reach..." then "by/to/within [<≤~] N"
                in the same clause;
  error         "re-exposure/held-out/log-radiance/log [RMS] error" in a sentence with a
                decimal number, a percentage or "N code(s)";
  peer          "than/below/above/beats/vs/versus/against" then a peer tool (OpenCV, pcond,
                Radiance, OIIO, pfstools, Mitsuba, pbrt), in a sentence with a digit;
  differs       "differs/differ by N" or "error of N";
  bit-exact     "bit-exact" or "bit-for-bit" (an equality that only a run can show).

Specification figures (a constant, a range, a tolerance the code enforces, a table's span)
match none of them; the self-test plants such a block and expects it to pass.

A block with a cue passes only if it holds a pointer `docs/measurements.md #N` (N the issue
number of a section) and docs/measurements.md has a `## ` heading containing `#N`; a pointer
to a missing section fails by itself. Everything else is reported with file, line and cue,
and the exit status is 1.
"""

import os
import re
import sys
import tempfile

NUM = r"\d[\d,.]*"
CUES = [
    ("measured",
     re.compile(r"\bmeasur(?:ed|ements?|ing)\b", re.I),
     re.compile(r"\bmeasured\s+(?:size\s+)?(?:tables?|spectr\w*|values?|data)\b"
                r"|\b(?:no|not)\s+(?:a\s+)?measured\b|\bmeasured\s+in\b", re.I)),
    ("time",
     re.compile(r"(?=.*" + NUM + r"\s*(?:ms|s|min|h)\b)"
                r"(?=.*\b(?:cpu|wall|takes?|took|instead of)\b)", re.I),
     None),
    ("factor",
     re.compile(NUM + r"\s*×(?!\s*\d)|" + NUM +
                r"\s*times\s+(?:faster|slower|fewer|more)\b", re.I),
     None),
    ("before/after",
     re.compile(NUM + r"\s*(?:→|->)\s*" + NUM + r"|(?=.*\b(?:error|rms|residual|score|cost)\b)"
                r".*?\bfrom\s+" + NUM + r"(?:\s*[–-]\s*" + NUM + r")?\s+to\s+" + NUM, re.I),
     None),
    ("result",
     re.compile(r"\b(?:changes?|falls?|fell|drops?|pulled back|reach\w*)\b[^.;]*?"
                r"\b(?:by|to|within)\s*[<≤~]?\s*" + NUM, re.I),
     None),
    ("error",
     re.compile(r"\b(?:re-exposure|held-out|log-radiance|log)\s+(?:rms\s+)?error\b", re.I),
     None),
    ("peer",
     re.compile(r"(?=.*\d)(?=.*\b(?:than|below|above|beats?|vs\.?|versus|against)\s+"
                r"(?:opencv|pcond|radiance|oiio|pfstools|mitsuba|pbrt)\b)", re.I),
     None),
    ("differs",
     re.compile(r"\bdiffers?\s+by\s+" + NUM + r"|\berror\s+of\s+" + NUM, re.I),
     None),
    ("bit-exact", re.compile(r"\bbit-(?:exact|for-bit)\b", re.I), None),
]
POINTER = re.compile(r"docs/measurements\.md\s+#(\d+)")
HEADING = re.compile(r"^##\s.*#(\d+)\b", re.M)
SENTENCE_END = re.compile(r"(?<=[.!?])\s+(?=[A-Z(*])")


def comment_blocks(text):
    """Yields each comment block as a list of (line number, comment text)."""
    block = []
    for number, line in enumerate(text.splitlines(), 1):
        code, sep, comment = line.partition("//")
        if sep and not code.strip():
            block.append((number, comment.lstrip("/<")))
            continue
        if block:
            yield block
            block = []
        if sep and "\"" not in code:  # a trailing comment after code is a block of its own
            yield [(number, comment.lstrip("/<"))]
    if block:
        yield block


def sentences(block):
    """Splits a block into sentences; yields (line number of each character, sentence)."""
    text, lines = "", []
    for number, comment in block:
        piece = comment.strip() + " "
        text += piece
        lines += [number] * len(piece)
    start = 0
    for m in SENTENCE_END.finditer(text):
        yield lines[start:m.end()], text[start:m.end()]
        start = m.end()
    if start < len(text):
        yield lines[start:], text[start:]


def cues_of(sentence):
    """Yields (cue name, offset of the match) for each cue the sentence matches."""
    for name, pattern, unless in CUES:
        m = pattern.search(sentence)
        if not m or (unless and unless.search(sentence)):
            continue
        if name == "measured" and not re.search(r"\d", sentence):
            continue
        if name == "error" and not re.search(r"\d\.\d|\d\s*%|\d\s*code", sentence):
            continue
        yield name, m.start()


def check(root):
    """Returns the list of violations (strings) for the tree at root."""
    include = os.path.join(root, "libhdr", "include")
    doc_path = os.path.join(root, "docs", "measurements.md")
    sections = set()
    if os.path.exists(doc_path):
        with open(doc_path, encoding="utf-8") as f:
            sections = set(HEADING.findall(f.read()))
    problems = []
    for dirpath, _, files in os.walk(include):
        for name in sorted(files):
            if not name.endswith(".h"):
                continue
            path = os.path.join(dirpath, name)
            rel = os.path.relpath(path, root)
            with open(path, encoding="utf-8") as f:
                text = f.read()
            for block in comment_blocks(text):
                joined = " ".join(c for _, c in block)
                pointers = POINTER.findall(joined)
                for p in pointers:
                    if p not in sections:
                        problems.append(f"{rel}:{block[0][0]}: pointer to docs/measurements.md "
                                        f"#{p}, but no '## ' heading there contains #{p}")
                if pointers:
                    continue
                for line_of, sentence in sentences(block):
                    for cue, at in cues_of(sentence):
                        problems.append(f"{rel}:{line_of[at]}: measured figure ({cue}) without "
                                        f"a pointer to docs/measurements.md #N: "
                                        f"{sentence.strip()[:160]}")
    return problems


def self_test():
    planted = {
        "measured": "/// Measured on the Nikon stack: 0.33 on average.",
        "time": "/// A 12 MP image takes 0.4 s of CPU.",
        "factor": "/// Paths take about 12× fewer events.",
        "before/after": "/// The error falls 5.19 → 4.34 code values.",
        "peer": "/// Our score is 3.1, below OpenCV's.",
        "differs": "/// The veil differs by 3% on average.",
        "result": "/// On the synthetic stacks the radiance changes by < 0.001.",
        "error": "/// Lowers the re-exposure error on the real stacks 2-16%.",
        "bit-exact": "/// Combined parts are bit-exact.",
    }
    clean = ("/// A 3×3 neighbourhood, 2.5% (pcond CVRATIO), 1/250 s, a measured spectrum of\n"
             "/// 300-700 nm, no measured size table: 10-500 µm.\n")
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        os.makedirs(os.path.join(tmp, "libhdr", "include", "hdr", "x"))
        os.makedirs(os.path.join(tmp, "docs"))
        with open(os.path.join(tmp, "docs", "measurements.md"), "w", encoding="utf-8") as f:
            f.write("# Measurements\n\n## #15: claims\n")
        header = os.path.join(tmp, "libhdr", "include", "hdr", "x", "x.h")

        def run(body):
            with open(header, "w", encoding="utf-8") as f:
                f.write("#pragma once\n" + body + "int f();\n")
            return check(tmp)

        if run(clean):
            failures.append(f"specification figures were flagged: {run(clean)}")
        for cue, line in planted.items():
            found = run(line + "\n")
            if not any(f"({cue})" in p for p in found):
                failures.append(f"cue '{cue}' not caught in: {line} -> {found}")
            if run(line + "\n/// Figures: docs/measurements.md #15.\n"):
                failures.append(f"cue '{cue}' with a pointer still failed")
            if not run(line + "\n/// Figures: docs/measurements.md #99.\n"):
                failures.append(f"cue '{cue}' with a pointer to a missing section passed")
        # A pointer in another block does not cover the figure.
        if not run(planted["time"] + "\nint g();\n/// docs/measurements.md #15\n"):
            failures.append("a pointer in a different comment block was accepted")
    for f in failures:
        print("self-test FAILED:", f)
    if not failures:
        print(f"self-test passed: {len(planted)} planted figures caught, pointers honoured")
    return 1 if failures else 0


def main(argv):
    if len(argv) == 2 and argv[1] == "--self-test":
        return self_test()
    if len(argv) != 2:
        print(__doc__)
        return 2
    problems = check(argv[1])
    for p in problems:
        print(p)
    if problems:
        print(f"{len(problems)} measured figure(s) in libhdr/include without a pointer: move "
              "each to docs/measurements.md with its command and point there (see this "
              "script's docstring for the rule)")
        return 1
    print("no measured figure in libhdr/include without a pointer to docs/measurements.md")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
