// SPDX-License-Identifier: MIT
#include "support/test_support.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

namespace hdr::test {

std::string shared_data(const std::string& rel) {
    std::filesystem::path p = std::filesystem::path(HDR_SHARED_DATA_DIR) / rel;
    if (!std::filesystem::exists(p)) {
        ADD_FAILURE() << "shared test data missing: " << p;
    }
    return p.string();
}

std::string test_data(const std::string& rel) {
    return (std::filesystem::path(HDR_TEST_DATA_DIR) / rel).string();
}

std::string source_path(const std::string& rel) {
    return (std::filesystem::path(HDR_SOURCE_DIR) / rel).string();
}

TempDir::TempDir() {
    static std::atomic<int> counter{0};
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "hdr";
    std::replace(name.begin(), name.end(), '/', '_');
    path_ =
        std::filesystem::temp_directory_path() /
        ("hdr-test-" + name + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
}

size_t TempDir::entry_count() const {
    return static_cast<size_t>(std::distance(std::filesystem::directory_iterator(path_),
                                             std::filesystem::directory_iterator()));
}

namespace {

// The difference of one pair of samples, for the two helpers below: equal values (including
// equal infinities) differ by 0; a NaN on either side (NaN != NaN), or one side infinite, makes the
// pair differ by NaN / infinity, so that no EXPECT_LE(d, tol) can pass over it. (A plain
// std::max(m, d) would skip a NaN d: every comparison with NaN is false.)
enum class PairKind { kEqual, kNan, kInfinite, kFinite };

PairKind classify(float a, float b) {
    if (a == b) {
        return PairKind::kEqual;
    }
    if (std::isnan(a) || std::isnan(b)) {
        return PairKind::kNan;
    }
    if (std::isinf(a) || std::isinf(b)) {
        return PairKind::kInfinite;
    }
    return PairKind::kFinite;
}

template <typename PairDiff>
double max_pair_diff(const Image& a, const Image& b, PairDiff diff) {
    if (a.width() != b.width() || a.height() != b.height() || a.channels() != b.channels()) {
        return std::numeric_limits<double>::infinity();
    }
    double m = 0.0;
    auto da = a.data();
    auto db = b.data();
    for (size_t i = 0; i < da.size(); ++i) {
        switch (classify(da[i], db[i])) {
            case PairKind::kEqual:
                break;
            case PairKind::kNan:
                return std::numeric_limits<double>::quiet_NaN();
            case PairKind::kInfinite:
                m = std::numeric_limits<double>::infinity();
                break;
            case PairKind::kFinite:
                m = std::max(m, diff(double(da[i]), double(db[i])));
                break;
        }
    }
    return m;
}

}  // namespace

double max_abs_diff(const Image& a, const Image& b) {
    return max_pair_diff(a, b, [](double x, double y) { return std::abs(x - y); });
}

double max_rel_diff(const Image& a, const Image& b, double floor) {
    return max_pair_diff(a, b, [floor](double x, double y) {
        return std::abs(x - y) / std::max({std::abs(x), std::abs(y), floor});
    });
}

CliRun run_tool(const std::string& exe, const std::string& args) {
    CliRun r;
    const std::string cmd = exe + " " + args + " 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    char buf[512];
    while (p != nullptr && std::fgets(buf, sizeof buf, p) != nullptr) {
        r.out += buf;
    }
    const int status = p != nullptr ? pclose(p) : -1;
    r.code = status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

void expect_usage_errors(const std::string& exe, std::span<const UsageCase> cases) {
    for (const UsageCase& c : cases) {
        const CliRun r = run_tool(exe, c.args);
        EXPECT_EQ(r.code, 1) << c.args << "\n" << r.out;
        EXPECT_NE(r.out.find(c.message), std::string::npos) << c.args << "\n" << r.out;
    }
}

}  // namespace hdr::test
