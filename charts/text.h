#pragma once
/// @file
/// Small text utilities shared by every library: names, numbers, lists and whole-file reads.

#include <string>
#include <string_view>
#include <vector>

namespace gradeflow {

/// `[A-Za-z_][A-Za-z0-9_]*`: step, transition and variable ids, loop names.
bool IsIdentifier(std::string_view s);

/// Identifiers joined by dots (`u1`, `LC1.sp`), as tags are named.
bool IsTagName(std::string_view s);

/// Parses a whole text as a finite number (an optional leading '+' allowed), e.g. the value of
/// a command-line `NAME=VALUE`. @returns false for anything else.
bool ParseNumber(std::string_view s, double* out);

/// "a, b, c": names in messages.
std::string JoinNames(const std::vector<std::string>& names);

/// Reads a whole file. @returns false when it cannot be opened or read, or is not a regular
/// file (a directory, a FIFO, a device: refused without blocking or reading from it); *why
/// (when given) then says why, to follow "PATH: ", e.g. "is a directory", "permission denied",
/// "no such file or directory".
bool ReadTextFile(const std::string& path, std::string* out, std::string* why = nullptr);

}  // namespace gradeflow
