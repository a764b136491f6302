#pragma once
/// @file
/// Whole files read and written: what every library that touches the disk uses (base/, the
/// bottom layer).

#include <string>
#include <string_view>

namespace gradeflow {

/// Reads a whole file. @returns false when it cannot be opened or read, or is not a regular
/// file (a directory, a FIFO, a device: refused without blocking or reading from it); *why
/// (when given) then says why, to follow "PATH: ", e.g. "is a directory", "permission denied",
/// "no such file or directory".
bool ReadTextFile(const std::string& path, std::string* out, std::string* why = nullptr);

/// Replaces the file at `path` with `bytes` atomically: written to "PATH.tmp", flushed to the
/// disk, then renamed over `path`, so that a reader (or a crash) sees the old file or the new
/// one, never a part. @returns false with *why (naming the file) when it cannot; `path` is
/// then as it was.
bool WriteFileAtomically(const std::string& path, std::string_view bytes, std::string* why = nullptr);

}  // namespace gradeflow
