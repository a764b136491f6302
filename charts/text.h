#pragma once
/// @file
/// Small text utilities shared by every library: names and whole-file reads.

#include <string>
#include <string_view>

namespace gradeflow {

/// `[A-Za-z_][A-Za-z0-9_]*`: step, transition and variable ids, loop names.
bool IsIdentifier(std::string_view s);

/// Identifiers joined by dots (`u1`, `LC1.sp`), as tags are named.
bool IsTagName(std::string_view s);

/// Reads a whole file. @returns false when it cannot be opened or read.
bool ReadTextFile(const std::string& path, std::string* out);

}  // namespace gradeflow
