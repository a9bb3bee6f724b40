// SPDX-License-Identifier: MIT
// The helpers of apps/common that every tool shares (issue #20): progress lines with an ETA,
// the thread cap, memory checks, readable range validators, refused flags, typo suggestions,
// repeated files and output extensions.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hdr/core/format.h"

#include "common/cli.h"
#include "common/options.h"
#include "common/resources.h"
#include "support/test_support.h"

namespace {

using namespace hdr;

// --- Progress ------------------------------------------------------------------------------

TEST(Progress, DurationsReadAsMinutesAndSeconds) {
    EXPECT_EQ(cli::format_duration(0.4), "0s");
    EXPECT_EQ(cli::format_duration(42.0), "42s");
    EXPECT_EQ(cli::format_duration(59.6), "1m00s");
    EXPECT_EQ(cli::format_duration(65.0), "1m05s");
    EXPECT_EQ(cli::format_duration(3599.0), "59m59s");
    EXPECT_EQ(cli::format_duration(7380.0), "2h03m");
    EXPECT_EQ(cli::format_duration(-3.0), "0s");
}

TEST(Progress, TextHasTheEtaOnceItMeansSomething) {
    // 42 % done after 47 s: 47 * 0.58 / 0.42 = 64.9 s left.
    EXPECT_EQ(cli::progress_text("hdr-render: rendering", 0.42, 47.0),
              "hdr-render: rendering 42% (ETA 1m05s)");
    EXPECT_EQ(cli::progress_text("x", 0.5, 0.2), "x 50%");  // under a second: no estimate
    EXPECT_EQ(cli::progress_text("x", 0.0, 10.0), "x 0%");  // nothing done: no estimate
    EXPECT_EQ(cli::progress_text("x", 1.0, 10.0), "x 100%");
    EXPECT_EQ(cli::progress_text("x", 1.7, 10.0), "x 100%");  // clamped
}

// Reads back what a printer wrote to a temporary stream.
std::string contents(std::FILE* f) {
    std::fflush(f);
    std::rewind(f);
    std::string s;
    char buf[256];
    size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) {
        s.append(buf, n);
    }
    return s;
}

TEST(Progress, PlainLinesAtQuartersWithEta) {
    std::FILE* f = std::tmpfile();
    ASSERT_NE(f, nullptr);
    double t = 0.0;
    {
        cli::ProgressPrinter p("tool: work", false, cli::ProgressSink{f, false, [&] { return t; }});
        for (int i = 0; i <= 100; ++i) {
            t = i * 0.5;  // 50 s in all
            p.update(i / 100.0);
        }
        p.finish();
    }
    // 25 % after 12.5 s -> 37.5 s left (rounded to 38 s); 50 %: 25 s; 75 %: 12.5 s (13 s).
    EXPECT_EQ(contents(f),
              "tool: work 0%\n"
              "tool: work 25% (ETA 38s)\n"
              "tool: work 50% (ETA 25s)\n"
              "tool: work 75% (ETA 13s)\n"
              "tool: work 100%\n");
    std::fclose(f);
}

TEST(Progress, TerminalRewritesOneLineAndEndsWithTheTimeTaken) {
    std::FILE* f = std::tmpfile();
    ASSERT_NE(f, nullptr);
    double t = 0.0;
    cli::ProgressPrinter p("t", false, cli::ProgressSink{f, true, [&] { return t; }});
    p.update(0.0);
    t = 0.05;
    p.update(0.3);  // within 0.1 s of the last line: skipped
    t = 2.0;
    p.update(0.5);  // 2 s for half: ETA 2 s
    t = 2.5;
    p.update(0.5);  // same percentage within a second: skipped
    t = 3.5;
    p.update(0.5);  // same percentage after a second: the ETA moves (3.5 s left)
    t = 4.0;
    p.finish();
    p.update(0.9);  // after finish: nothing
    EXPECT_EQ(contents(f), "\rt 0%\rt 50% (ETA 2s)\rt 50% (ETA 4s)\rt 100% (4s)   \n");
    std::fclose(f);
}

TEST(Progress, QuietPrintsNothing) {
    std::FILE* f = std::tmpfile();
    ASSERT_NE(f, nullptr);
    {
        cli::ProgressPrinter p("t", true, cli::ProgressSink{f, false, [] { return 5.0; }});
        p.update(0.5);
        p.finish();
    }
    EXPECT_EQ(contents(f), "");
    std::fclose(f);
}

// --- Threads and memory --------------------------------------------------------------------

TEST(Resources, ThreadsAreCappedAtTheHardware) {
    const int hw = cli::hardware_threads();
    ASSERT_GE(hw, 1);
    bool capped = true;
    EXPECT_EQ(cli::capped_threads(0, &capped), 0);  // 0 stays "all cores"
    EXPECT_FALSE(capped);
    EXPECT_EQ(cli::capped_threads(hw, &capped), hw);
    EXPECT_FALSE(capped);
    EXPECT_EQ(cli::capped_threads(100000, &capped), hw);
    EXPECT_TRUE(capped);
    const cli::ThreadLimit limit("test", 100000, true);
    EXPECT_EQ(limit.threads(), hw);
}

TEST(Resources, MemoryChecksGiveTheFigure) {
    EXPECT_EQ(format_bytes(512), "512 B");
    EXPECT_EQ(format_bytes(9'600'000'000ULL), "9.6 GB");
    EXPECT_EQ(format_bytes(120'000'000'000ULL), "120 GB");
    EXPECT_EQ(format_bytes(999'999), "1.0 MB");
    EXPECT_TRUE(cli::check_memory("x", 1000, 2000).ok());
    Result<void> r = cli::check_memory("--size 100000x100000", 120'000'000'000ULL, 8'000'000'000);
    test::expect_error(r, ErrorCode::kInvalidArgument, "--size 100000x100000", "120 GB");
    EXPECT_NE(r.error().message.find("8.0 GB"), std::string::npos) << r.error();
    EXPECT_GT(cli::physical_memory_bytes(), 0u);
}

// --- Options -------------------------------------------------------------------------------

// Parses `args` with the shared parser; returns the exit code (0 on success) and, in *err,
// what it printed on stderr.
int parse_args(CLI::App& app, std::vector<std::string> args, std::string* err) {
    std::vector<char*> argv;
    std::string name = app.get_name();
    argv.push_back(name.data());
    for (std::string& a : args) {
        argv.push_back(a.data());
    }
    testing::internal::CaptureStderr();
    int rc = 0;
    const bool ok = cli::parse(app, static_cast<int>(argv.size()), argv.data(), &rc);
    *err = testing::internal::GetCapturedStderr();
    return ok ? 0 : rc;
}

TEST(Options, RangeMessagesAreReadable) {
    CLI::App app("t");
    app.name("tool");
    int samples = 1;
    double lambda = 1, f = 0.5;
    app.add_option("--samples", samples)->check(cli::greater_than(0));
    app.add_option("--lambda", lambda)->check(cli::at_least(0));
    app.add_option("--fraction", f)->check(cli::in_range(0, 1));
    std::string err;
    EXPECT_EQ(parse_args(app, {"--samples", "0"}, &err), cli::kExitUsage);
    EXPECT_NE(err.find("tool: error: --samples: must be > 0, got 0"), std::string::npos) << err;
    // CLI11's own validators said "Value 0 not in range 0.000000 to 1797693134862315..."
    EXPECT_EQ(err.find("0.000000"), std::string::npos) << err;
    EXPECT_LT(err.size(), 80u) << err;
    EXPECT_EQ(parse_args(app, {"--lambda", "-1e-3"}, &err), cli::kExitUsage);
    EXPECT_NE(err.find("--lambda: must be >= 0, got -1e-3"), std::string::npos) << err;
    EXPECT_EQ(parse_args(app, {"--fraction", "1.5"}, &err), cli::kExitUsage);
    EXPECT_NE(err.find("--fraction: must be in [0, 1], got 1.5"), std::string::npos) << err;
    EXPECT_EQ(parse_args(app, {"--lambda", "abc"}, &err), cli::kExitUsage);
    EXPECT_NE(err.find("--lambda: 'abc' is not a number"), std::string::npos) << err;
    EXPECT_EQ(parse_args(app, {"--samples", "2.5"}, &err), cli::kExitUsage);
    EXPECT_NE(err.find("--samples: '2.5' is not an integer"), std::string::npos) << err;
    EXPECT_EQ(parse_args(app, {"--samples", "3", "--fraction", "1"}, &err), 0) << err;
    EXPECT_EQ(samples, 3);
}

TEST(Options, TyposAreNamedWithTheClosestOption) {
    CLI::App app("t");
    app.name("tool");
    int threads = 0;
    bool quiet = false;
    cli::add_threads_option(app, &threads);
    cli::add_quiet_flag(app, &quiet);
    app.add_option("--probe-width", threads);
    std::string err;
    EXPECT_EQ(parse_args(app, {"--treads", "2"}, &err), cli::kExitUsage);
    EXPECT_NE(err.find("tool: error: unknown option --treads; did you mean --threads?"),
              std::string::npos)
        << err;
    EXPECT_EQ(parse_args(app, {"--probe-widht=4"}, &err), cli::kExitUsage);
    EXPECT_NE(err.find("unknown option --probe-widht; did you mean --probe-width?"),
              std::string::npos)
        << err;
    EXPECT_EQ(parse_args(app, {"--frobnicate"}, &err), cli::kExitUsage);
    EXPECT_NE(err.find("unknown option --frobnicate (see --help)"), std::string::npos) << err;
    EXPECT_EQ(parse_args(app, {"stray"}, &err), cli::kExitUsage);
    EXPECT_NE(err.find("unexpected argument 'stray'"), std::string::npos) << err;
    EXPECT_EQ(cli::closest_option(app, "--quite"), "--quiet");
    EXPECT_EQ(cli::closest_option(app, "-r"), std::nullopt);  // "-q" is 1 edit, but too short
    EXPECT_EQ(cli::edit_distance("treads", "threads"), 1);
    EXPECT_EQ(cli::edit_distance("", "abc"), 3);
    EXPECT_EQ(cli::edit_distance("kitten", "sitting"), 3);
}

TEST(Options, FlagsThatDoNotApplyAreRefusedByName) {
    CLI::App app("t");
    int a = 0, b = 0, c = 0;
    app.add_option("--samples", a);
    app.add_option("--lambda", b);
    app.add_option("--other", c);
    std::string err;
    ASSERT_EQ(parse_args(app, {"--other", "1"}, &err), 0);
    EXPECT_TRUE(cli::refuse_given(app, {"--samples", "--lambda"}, "with --linear").ok());
    ASSERT_EQ(parse_args(app, {"--lambda", "1", "--samples", "2"}, &err), 0);
    EXPECT_EQ(cli::given(app, {"--samples", "--lambda", "--other"}),
              (std::vector<std::string>{"--samples", "--lambda"}));
    Result<void> r = cli::refuse_given(app, {"--samples", "--lambda"}, "with --linear");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
    EXPECT_EQ(r.error().message, "--samples and --lambda do not apply with --linear");
}

TEST(Options, RepeatedFilesAreFoundHoweverSpelled) {
    test::TempDir dir;
    for (const char* n : {"a.jpg", "b.jpg"}) {
        std::ofstream(dir.file(n)) << "x";
    }
    std::filesystem::create_symlink(dir.file("a.jpg"), dir.file("link.jpg"));
    EXPECT_TRUE(cli::check_distinct_files({dir.file("a.jpg"), dir.file("b.jpg")}, "frames").ok());
    test::expect_error(cli::check_distinct_files({dir.file("a.jpg"), dir.file("a.jpg")}, "frames"),
                       ErrorCode::kInvalidArgument,
                       dir.file("a.jpg"),
                       "given twice in frames (positions 1 and 2)");
    const std::string dotted = (dir.path() / "." / "a.jpg").string();
    test::expect_error(
        cli::check_distinct_files({dir.file("b.jpg"), dir.file("a.jpg"), dotted}, "frames"),
        ErrorCode::kInvalidArgument,
        dotted,
        "positions 2 and 3");
    test::expect_error(
        cli::check_distinct_files({dir.file("link.jpg"), dir.file("a.jpg")}, "--combine"),
        ErrorCode::kInvalidArgument,
        "link.jpg",
        "in --combine");
    // Files that do not exist yet are compared by their normalised paths.
    EXPECT_FALSE(cli::check_distinct_files(
                     {dir.file("new.exr"), (dir.path() / "x/../new.exr").string()}, "outputs")
                     .ok());
}

TEST(Options, OutputExtensionsAreUsageErrors) {
    Result<io::FileFormat> f =
        cli::check_output_extension("x.exr", {io::FileFormat::kExr, io::FileFormat::kRgbe});
    ASSERT_TRUE(f.ok());
    EXPECT_EQ(*f, io::FileFormat::kExr);
    test::expect_error(
        cli::check_output_extension("x.bmp", {io::FileFormat::kExr, io::FileFormat::kRgbe}),
        ErrorCode::kInvalidArgument,
        "x.bmp",
        "(use .exr or .hdr)");
    test::expect_error(
        cli::check_output_extension(
            "x.png", {io::FileFormat::kRgbe, io::FileFormat::kExr, io::FileFormat::kPfm}),
        ErrorCode::kInvalidArgument,
        "x.png",
        "output cannot be PNG (use .hdr, .exr or .pfm)");
    EXPECT_EQ(
        cli::exit_code_for(cli::check_output_extension("x.bmp", {io::FileFormat::kExr}).error()),
        cli::kExitUsage);
}

}  // namespace
