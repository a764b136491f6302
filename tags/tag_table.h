#pragma once
/// @file
/// The tag table: the one surface through which charts, the DCS simulation and operators
/// exchange process values. A tag has a name, a value, a type, a unit, limits, the time of its
/// last change, a quality and the name of its last writer.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "base/value_type.h"

namespace gradeflow::tags {

/// Quality of a value: good; bad (the source failed — conditions that read it do not fire);
/// stale (not refreshed when expected; the value is shown but flagged).
enum class Quality : std::uint8_t { kGood, kBad, kStale };
const char* QualityName(Quality q);

struct TagInfo {
  std::string name;
  ValueType type{ValueType::kReal};
  std::string unit;
  std::string description;
  std::optional<double> min;
  std::optional<double> max;
  double initial{0};
  /// The plant quantity the tag stands for when it is not named after it ("u1" for the
  /// feedforward of the loop that drives pump 1); TagCatalog::Entry::alias.
  std::string alias{};
};

/// Name → value table. Tags are declared up front; their number does not change while the
/// table is in use, so indices stay valid and reading or writing never allocates.
class TagTable {
 public:
  TagTable() = default;

  /// Declares a tag. @returns its index. @throws std::invalid_argument for a bad or duplicate name.
  std::size_t Declare(TagInfo info);

  /// @returns the index of a tag, or std::nullopt.
  std::optional<std::size_t> Find(std::string_view name) const;

  std::size_t size() const { return info_.size(); }
  const TagInfo& info(std::size_t i) const { return info_[i]; }
  double value(std::size_t i) const { return value_[i]; }
  double timestamp(std::size_t i) const { return stamp_[i]; }
  Quality quality(std::size_t i) const { return quality_[i]; }
  const std::string& owner(std::size_t i) const { return owner_[i]; }

  /// Writes a value (converted to the tag's type: int truncates, bool is 0 or 1), unchecked:
  /// for the plant, the DCS and the chart that owns the tag.
  void Write(std::size_t i, double v, double time, std::string_view owner);
  void SetQuality(std::size_t i, Quality q) { quality_[i] = q; }

  /// Ownership: a running chart claims the tags it writes; others may not write them unless
  /// they take them over. An empty claimant means nobody owns the tag.
  const std::string& claimant(std::size_t i) const { return claimant_[i]; }
  void Claim(std::size_t i, std::string_view owner) { claimant_[i].assign(owner); }
  /// Releases every tag claimed by `owner`.
  void ReleaseAll(std::string_view owner);

  /// A lock: while set, only `by` writes the tag (e.g. a loop's output while the loop is in
  /// auto); checked writes are refused with `reason`, even with takeover, and a chart's
  /// writes are dropped with a warning. Read-only tags (TagInfo::read_only) are locked from
  /// their declaration on (without a lock holder). Lock and Unlock do not allocate once `by`
  /// and `reason` fit in the strings' capacity.
  void Lock(std::size_t i, std::string_view by, std::string_view reason);
  void Unlock(std::size_t i);
  /// Who holds the lock on a tag (empty: none), and why.
  const std::string& locked_by(std::size_t i) const { return lock_[i]; }
  const std::string& lock_reason(std::size_t i) const { return lock_reason_[i]; }
  /// Read-only tags: only their source writes them (a plant measurement, an input a DCS loop
  /// drives). Charts, operators and plant systems cannot write them; the chart builder refuses
  /// a chart that does (TagCatalog::Entry::read_only). `reason` says why, in words, as a
  /// predicate: "is measured by the plant".
  void SetReadOnly(std::size_t i, std::string_view reason) { read_only_[i].assign(reason); }
  /// Why a tag is read-only; empty when it is not.
  const std::string& read_only(std::size_t i) const { return read_only_[i]; }
  /// Whether `writer` may write the tag now: not read-only, and not locked by someone else.
  bool Writable(std::size_t i, std::string_view writer) const {
    return read_only_[i].empty() && (lock_[i].empty() || lock_[i] == writer);
  }

  enum class WriteStatus : std::uint8_t { kOk, kUnknownTag, kOutOfBounds, kNotFinite, kOwned, kReadOnly };
  /// A write from outside (an operator, a plant system): checked against the tag's bounds and
  /// ownership and locks. With `takeover`, a tag owned by someone else is claimed by `writer`;
  /// a locked or read-only tag is refused whatever `takeover` says (kReadOnly).
  /// @returns the status and, unless kOk, a message naming the tag and the reason.
  WriteStatus CheckedWrite(std::string_view name, double v, double time, std::string_view writer,
                           bool takeover, std::string* message);

  /// The catalog used to check charts against this table.
  TagCatalog Catalog() const;

 private:
  std::vector<TagInfo> info_;
  std::vector<double> value_;
  std::vector<double> stamp_;
  std::vector<Quality> quality_;
  std::vector<std::string> owner_;
  std::vector<std::string> claimant_;
  std::vector<std::string> lock_;
  std::vector<std::string> read_only_;
  std::vector<std::string> lock_reason_;
  std::unordered_map<std::string, std::size_t> index_;
};

/// Converts a value to a type: int truncates toward zero, bool is 1 when true (non-zero, not NaN).
double Coerce(ValueType type, double v);

/// Reads a tag table file (docs/chart-format.md, "Tag tables"):
/// {"tags": [{"name": "u1", "value": 2.89, "type": "real", "unit": "V", "min": 0, "max": 10}]}.
/// @returns false with every problem (file and position) in *errors.
bool LoadTagFile(const std::string& path, TagTable* table, std::vector<std::string>* errors);
bool ParseTagJson(std::string_view json, const std::string& file, TagTable* table,
                  std::vector<std::string>* errors);

}  // namespace gradeflow::tags
