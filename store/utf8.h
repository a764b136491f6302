#pragma once
/// @file
/// UTF-8 checks for text that comes from outside (requests, files, old databases): everything
/// the server answers, logs or stores is well-formed UTF-8 (docs/security.md, "Bad input").

#include <cstddef>
#include <string>
#include <string_view>

namespace gradeflow {

/// Whether `s` is well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates, nothing above
/// U+10FFFF). When it is not and `bad` is given, *bad is the offset of the first byte that is
/// not part of a well-formed sequence.
bool IsUtf8(std::string_view s, std::size_t* bad = nullptr);

/// `s` as well-formed UTF-8: every byte that is not part of a well-formed sequence becomes
/// U+FFFD (the replacement character). When the result would be longer than `max_bytes`, it is
/// cut at a character boundary and "…" appended (the result then has at most max_bytes + 3
/// bytes).
std::string ToUtf8(std::string_view s, std::size_t max_bytes = std::string::npos);

}  // namespace gradeflow
