// SPDX-License-Identifier: MIT
#include "hdr/core/error.h"

namespace hdr {

const char* to_string(ErrorCode code) {
    switch (code) {
        case ErrorCode::kInvalidArgument:
            return "invalid argument";
        case ErrorCode::kInvalidData:
            return "invalid data";
        case ErrorCode::kIoError:
            return "I/O error";
        case ErrorCode::kCorruptData:
            return "corrupt data";
        case ErrorCode::kUnsupported:
            return "unsupported";
        case ErrorCode::kNotConverged:
            return "not converged";
        case ErrorCode::kInternal:
            return "internal error";
    }
    return "unknown error";
}

}  // namespace hdr
