// SPDX-License-Identifier: MIT
// The response CSV (hdr/pipeline/response_csv.h): round trip, the documented layout, and bad
// files named with their line.

#include "hdr/pipeline/response_csv.h"

#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "support/synthetic_stack.h"
#include "support/test_support.h"

namespace hdr::pipeline {
namespace {

using response::ResponseCurve;

void write_text(const std::string& path, const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
}

TEST(ResponseCurveCsv, RoundTripKeepsValues) {
    test::TempDir dir;
    const ResponseCurve curve = test::true_response(test::SyntheticStackParams{});
    const std::string path = dir.file("curve.csv");
    ASSERT_TRUE(write_response_csv(path, curve).ok());
    EXPECT_EQ(dir.entry_count(), 1u);
    Result<ResponseCurve> back = read_response_csv(path);
    ASSERT_TRUE(back.ok()) << back.error();
    ASSERT_EQ(back->levels, 256);
    for (size_t c = 0; c < 3; ++c) {
        for (size_t z = 0; z < 256; ++z) {
            // 10 significant digits are written.
            EXPECT_NEAR(
                back->g[c][z], curve.g[c][z], 1e-8 * std::max(1.0, std::abs(curve.g[c][z])));
        }
    }
}

TEST(ResponseCurveCsv, HeaderAndRowsAreAsDocumented) {
    test::TempDir dir;
    const std::string path = dir.file("lin.csv");
    ASSERT_TRUE(write_response_csv(path, ResponseCurve::linear(256)).ok());
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "z,r,g,b");
    std::getline(in, line);
    EXPECT_EQ(line.substr(0, 2), "0,");
    int rows = 1;
    while (std::getline(in, line)) {
        ++rows;
    }
    EXPECT_EQ(rows, 256);
}

TEST(ResponseCurveCsv, BadFilesNameTheFileAndLine) {
    test::TempDir dir;

    struct Case {
        const char* name;
        std::string text;
        const char* fragment;
    };

    std::string ok_rows;
    for (int z = 0; z < 256; ++z) {
        ok_rows += std::to_string(z) + ",0,0,0\n";
    }
    const Case cases[] = {
        {"header.csv", "z,g,r,b\n" + ok_rows, "line 1: expected header 'z,r,g,b'"},
        {"empty.csv", "", "empty response file"},
        {"short.csv", "z,r,g,b\n0,0,0,0\n1,0,0,0\n", "has 2 rows"},
        {"nan.csv", "z,r,g,b\n0,0,nan,0\n", "line 2: expected 4 finite numbers"},
        {"text.csv", "z,r,g,b\n0,0,abc,0\n", "line 2: expected 4 finite numbers"},
        {"order.csv", "z,r,g,b\n0,0,0,0\n2,0,0,0\n", "line 3: expected z = 1"},
        {"trailing.csv", "z,r,g,b\n0,0,0,0,5\n", "line 2: trailing characters"},
    };
    for (const Case& k : cases) {
        const std::string path = dir.file(k.name);
        write_text(path, k.text);
        Result<ResponseCurve> r = read_response_csv(path);
        ASSERT_FALSE(r.ok()) << k.name;
        EXPECT_EQ(r.error().code, ErrorCode::kCorruptData) << k.name;
        EXPECT_NE(r.error().message.find(k.name), std::string::npos) << r.error();
        EXPECT_NE(r.error().message.find(k.fragment), std::string::npos) << r.error();
    }
    Result<ResponseCurve> missing = read_response_csv(dir.file("missing.csv"));
    ASSERT_FALSE(missing.ok());
    EXPECT_EQ(missing.error().code, ErrorCode::kIoError);
    EXPECT_NE(missing.error().message.find("missing.csv"), std::string::npos);
}

TEST(ResponseCurveCsv, WritingAnInvalidCurveFailsAndLeavesNoFile) {
    test::TempDir dir;
    ResponseCurve bad = ResponseCurve::linear(256);
    bad.g[2].pop_back();
    Result<void> r = write_response_csv(dir.file("bad.csv"), bad);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidData);
    EXPECT_NE(r.error().message.find("bad.csv"), std::string::npos) << r.error();
    EXPECT_EQ(dir.entry_count(), 0u);
}

}  // namespace
}  // namespace hdr::pipeline
