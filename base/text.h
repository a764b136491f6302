#pragma once
/// @file
/// Text shared by every library: names, numbers read and written, lists. The bottom layer
/// (base/): it uses nothing of the project.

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

// ---- numbers as text: the one formatter every library uses ----

/// The shortest text that reads back as the same double (std::to_chars): "0.1", "3", "1e+300",
/// "-0". For files other programs read back (chart XML, expressions, ST).
std::string FormatExact(double v);
/// At most `digits` significant digits, trailing zeros dropped (printf "%.<digits>g"):
/// FormatSignificant(1.0 / 3, 3) is "0.333". For messages and trends.
std::string FormatSignificant(double v, int digits);
/// `decimals` digits after the point (printf "%.<decimals>f"): FormatFixed(2.5, 2) is "2.50".
std::string FormatFixed(double v, int decimals);
/// Scientific notation with `decimals` digits after the point (printf "%.<decimals>e").
std::string FormatScientific(double v, int decimals);

/// The step a value is read to, for people: a thousandth of the decade of the span
/// (0 … 20 cm → 0.01 cm, 0 … 10 V → 0.01 V, 0 … 1000 → 1), 1 for integers and booleans.
/// 0 when the span is not finite (then FormatResolved keeps 4 significant digits).
double ResolutionFor(double min, double max, bool integral);
/// `v` rounded to the decimals of `resolution` (a power of ten; 1 and above: whole numbers),
/// as a person rounds the number as written — its shortest decimal form, half away from zero —
/// with trailing zeros dropped and no "-0": FormatResolved(4.5459e-18, 0.01) is "0",
/// FormatResolved(0.40907, 0.01) is "0.41", FormatResolved(0.15, 0.1) is "0.2",
/// FormatResolved(7, 0.01) is "7". A resolution of 0 gives FormatSignificant(v, 4).
std::string FormatResolved(double v, double resolution);

}  // namespace gradeflow
