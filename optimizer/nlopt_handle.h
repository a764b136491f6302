#pragma once
/// @file
/// Owns an NLopt optimizer (nlopt_create / nlopt_destroy). Move-only. Private to optimizer/.

#include <nlopt.h>

namespace gradeflow::optimizer {

class NloptHandle {
 public:
  NloptHandle() = default;
  /// Null (operator bool false) when NLopt cannot create it.
  NloptHandle(nlopt_algorithm algorithm, unsigned dimension) : opt_(nlopt_create(algorithm, dimension)) {}
  ~NloptHandle() { Reset(); }
  NloptHandle(NloptHandle&& other) noexcept : opt_(other.opt_) { other.opt_ = nullptr; }
  NloptHandle& operator=(NloptHandle&& other) noexcept {
    if (this != &other) {
      Reset();
      opt_ = other.opt_;
      other.opt_ = nullptr;
    }
    return *this;
  }
  NloptHandle(const NloptHandle&) = delete;
  NloptHandle& operator=(const NloptHandle&) = delete;

  nlopt_opt get() const { return opt_; }
  explicit operator bool() const { return opt_ != nullptr; }
  void Reset() {
    if (opt_ != nullptr) nlopt_destroy(opt_);
    opt_ = nullptr;
  }

 private:
  nlopt_opt opt_{nullptr};
};

}  // namespace gradeflow::optimizer
