// SPDX-License-Identifier: MIT
#pragma once

// Output files checked before any work (issue #20, "fail before the work"), for every tool.
// Separate from cli.h so that the tools' other shared helpers stay in their own file.

#include <string>
#include <vector>

#include "hdr/core/error.h"
#include "hdr/io/stack_file.h"

namespace hdr::cli {

/// An output file a tool is about to write, and the option that names it ("-o", "--plot").
struct OutputFile {
    std::string flag;
    std::string path;  ///< empty: the option was not given (skipped)
};

/// Checks every output before any work, so that a run never fails at its end on a name it
/// could have refused at its start. Each given path must:
///  - not be one of `inputs` (kInvalidArgument: "output would overwrite an input file");
///  - differ from every other output (kInvalidArgument: "g.exr: --plot and -o name the same
///    file");
///  - not be a directory, and lie in a directory that exists and is writable (kIoError:
///    "nodir/a.exr: directory 'nodir' does not exist").
/// Paths are compared after resolving "." / ".." and symbolic links, so "./a.exr" and
/// "a.exr" are one file. The exit codes follow (cli::exit_code_for): 1 for a name that is
/// wrong on the command line, 2 for a directory that cannot take the file.
Result<void> check_outputs(const std::vector<OutputFile>& outputs,
                           const std::vector<std::string>& inputs);

/// Batch mode: creates the directory of every output in `entries` that does not exist yet
/// (a manifest naming out/0001.exr with no out/ must not merge every stack and then fail to
/// write each), before any stack is merged. Errors (kIoError) name the manifest line.
Result<void> create_output_directories(const std::string& manifest,
                                       const std::vector<io::ManifestEntry>& entries);

}  // namespace hdr::cli
