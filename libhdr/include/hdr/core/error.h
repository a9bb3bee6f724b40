// SPDX-License-Identifier: MIT
#pragma once

/// Error handling for libhdr: one strategy, three channels (see STYLE.md section 4).
///
/// Use this for: input and I/O failures (`Result<T>` holding a value or an `Error`), and
/// programmer errors (`HDR_CHECK`, which aborts with file:line). Not for: algorithm outcomes
/// such as "did not converge", which go into report structs.
///
/// libhdr never throws across its API, never prints and never exits (except HDR_CHECK on a
/// broken precondition, which is a bug in the caller).

#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <utility>
#include <variant>

namespace hdr {

/// What went wrong, coarse enough for a CLI to map to an exit code and for tests to assert on.
enum class ErrorCode {
    kInvalidArgument,  ///< a parameter is out of its documented range (the caller's choice)
    /// The data handed in cannot be processed though every parameter is valid: frames of
    /// different sizes, duplicate or all-equal exposures, a response whose level count does
    /// not fit the frames. Distinct from kInvalidArgument so that a CLI can tell a bad flag
    /// (usage) from bad input (data) without re-mapping codes.
    kInvalidData,
    kIoError,       ///< a file could not be opened, read, written or renamed
    kCorruptData,   ///< a file's content contradicts its format
    kUnsupported,   ///< a valid file or request that libhdr does not handle
    kNotConverged,  ///< an iterative method failed in a way that leaves no usable result
    kInternal,      ///< a third-party library failed unexpectedly
};

/// Name of an error code, e.g. "corrupt data".
const char* to_string(ErrorCode code);

/// An error: a code and a message that names the file (where there is one) and the fault,
/// e.g. "in.hdr: scanline 12: RLE run overruns the scanline".
struct Error {
    ErrorCode code = ErrorCode::kInternal;
    std::string message;

    /// Returns a copy whose message is prefixed with `context + ": "`.
    Error with_context(const std::string& context) const {
        return Error{code, context + ": " + message};
    }

    std::string to_string() const { return std::string(hdr::to_string(code)) + ": " + message; }
};

inline std::ostream& operator<<(std::ostream& os, const Error& e) {
    return os << e.to_string();
}

/// Either a value of type T or an Error (a minimal std::expected, which g++ 12 lacks).
template <typename T>
class [[nodiscard]] Result {
public:
    Result(T value) : v_(std::move(value)) {}  // NOLINT: implicit by design

    Result(Error error) : v_(std::move(error)) {}  // NOLINT: implicit by design

    bool ok() const { return v_.index() == 0; }

    explicit operator bool() const { return ok(); }

    T& value() & {
        check_ok();
        return std::get<0>(v_);
    }

    const T& value() const& {
        check_ok();
        return std::get<0>(v_);
    }

    T&& value() && {
        check_ok();
        return std::get<0>(std::move(v_));
    }

    T& operator*() & { return value(); }

    const T& operator*() const& { return value(); }

    T&& operator*() && { return std::move(*this).value(); }

    T* operator->() { return &value(); }

    const T* operator->() const { return &value(); }

    /// The error; only valid when !ok().
    const Error& error() const {
        if (ok()) {
            std::cerr << "hdr::Result::error() called on a value\n";
            std::abort();
        }
        return std::get<1>(v_);
    }

private:
    void check_ok() const {
        if (!ok()) {
            std::cerr << "hdr::Result::value() called on an error: " << std::get<1>(v_) << "\n";
            std::abort();
        }
    }

    std::variant<T, Error> v_;
};

/// Result of an operation that returns nothing but may fail.
template <>
class [[nodiscard]] Result<void> {
public:
    Result() = default;

    Result(Error error) : error_(std::move(error)), ok_(false) {}  // NOLINT: implicit

    bool ok() const { return ok_; }

    explicit operator bool() const { return ok_; }

    const Error& error() const { return error_; }

private:
    Error error_;
    bool ok_ = true;
};

/// Convenience constructor: `return make_error(ErrorCode::kIoError, path, "cannot open");`
/// gives the message "path: cannot open". An empty `where` gives just the reason.
inline Error make_error(ErrorCode code, const std::string& where, const std::string& what) {
    return Error{code, where.empty() ? what : where + ": " + what};
}

namespace detail {

/// Collects a message with operator<< and aborts in its destructor (HDR_CHECK).
class CheckFailure {
public:
    CheckFailure(const char* file, int line, const char* cond) {
        stream_ << file << ":" << line << ": check failed: " << cond << " ";
    }

    [[noreturn]] ~CheckFailure() {
        std::cerr << stream_.str() << std::endl;
        std::abort();
    }

    template <typename V>
    CheckFailure& operator<<(const V& v) {
        stream_ << v;
        return *this;
    }

private:
    std::ostringstream stream_;
};

}  // namespace detail
}  // namespace hdr

/// Aborts with file:line and a message when `cond` is false. For broken preconditions only
/// (programmer errors); never for bad input data.
#define HDR_CHECK(cond) \
    if (cond) {         \
    } else              \
        ::hdr::detail::CheckFailure(__FILE__, __LINE__, #cond)

#ifdef NDEBUG
#define HDR_DCHECK(cond) \
    if (true) {          \
    } else               \
        ::hdr::detail::CheckFailure(__FILE__, __LINE__, #cond)
#else
#define HDR_DCHECK(cond) HDR_CHECK(cond)
#endif

#define HDR_CONCAT_IMPL_(a, b) a##b
#define HDR_CONCAT_(a, b) HDR_CONCAT_IMPL_(a, b)

/// `HDR_ASSIGN_OR_RETURN(lhs, expr)`: evaluates `expr` (a `Result<T>`); on error returns the
/// error from the enclosing function, else move-assigns the value to `lhs`, which may be a
/// declaration (`HDR_ASSIGN_OR_RETURN(Image img, read_image(path));`) or an lvalue. The
/// Abseil/Arrow idiom; expands to two statements, so do not use it as the body of an
/// unbraced if/else.
#define HDR_ASSIGN_OR_RETURN(lhs, expr) \
    HDR_ASSIGN_OR_RETURN_IMPL_(HDR_CONCAT_(hdr_result_, __LINE__), lhs, expr)
#define HDR_ASSIGN_OR_RETURN_IMPL_(tmp, lhs, expr) \
    auto tmp = (expr);                             \
    if (!tmp.ok()) {                               \
        return tmp.error();                        \
    }                                              \
    lhs = std::move(tmp).value()

/// Evaluates `expr` (a Result) and returns its error from the enclosing function if it failed.
#define HDR_RETURN_IF_ERROR(expr)       \
    do {                                \
        auto hdr_result_ = (expr);      \
        if (!hdr_result_.ok()) {        \
            return hdr_result_.error(); \
        }                               \
    } while (false)
