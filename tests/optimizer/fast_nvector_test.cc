// The optimizer's vector operations (optimizer/fast_nvector.h) against SUNDIALS's serial ones,
// through the generic N_Vector API as CVODES calls them, and through a clone.
#include <gtest/gtest.h>

#include <sundials/sundials_context.h>

#include <cmath>
#include <random>
#include <vector>

#include "optimizer/fast_nvector.h"

namespace gradeflow::optimizer::internal {
namespace {

class FastVectorOps : public ::testing::TestWithParam<int> {
 protected:
  void SetUp() override {
    ASSERT_EQ(SUNContext_Create(nullptr, &ctx_), 0);
    const int n = GetParam();
    std::mt19937_64 rng(static_cast<unsigned>(n));
    std::uniform_real_distribution<double> U(-3, 3);
    for (int k = 0; k < 4; ++k) {
      N_Vector a = N_VNew_Serial(n, ctx_), b = N_VNew_Serial(n, ctx_);
      for (int i = 0; i < n; ++i) NV_Ith_S(a, i) = NV_Ith_S(b, i) = U(rng) + (k == 3 ? 4.0 : 0.0);
      InstallFastVectorOps(b);
      ref_.push_back(a);
      fast_.push_back(b);
    }
  }
  void TearDown() override {
    for (N_Vector v : ref_) N_VDestroy(v);
    for (N_Vector v : fast_) N_VDestroy(v);
    SUNContext_Free(&ctx_);
  }
  // Every entry of the fast vector k equals the reference's (to rounding).
  void ExpectSame(int k, double tol = 0) {
    for (int i = 0; i < GetParam(); ++i)
      EXPECT_NEAR(NV_Ith_S(fast_[k], i), NV_Ith_S(ref_[k], i), tol * std::abs(NV_Ith_S(ref_[k], i))) << "entry " << i;
  }
  SUNContext ctx_{nullptr};
  std::vector<N_Vector> ref_, fast_;
};

TEST_P(FastVectorOps, LinearSumInEveryForm) {
  for (const auto& ab : std::vector<std::pair<double, double>>{{1, 1}, {1, -1}, {-1, 1}, {2.5, 1}, {1, 0.3}, {-0.7, 1.9}, {0, 2}}) {
    N_VLinearSum(ab.first, ref_[0], ab.second, ref_[1], ref_[2]);
    N_VLinearSum(ab.first, fast_[0], ab.second, fast_[1], fast_[2]);
    ExpectSame(2, 1e-15);
    // In place, as CVODES does (z is x or y).
    N_VLinearSum(ab.first, ref_[0], ab.second, ref_[1], ref_[1]);
    N_VLinearSum(ab.first, fast_[0], ab.second, fast_[1], fast_[1]);
    ExpectSame(1, 1e-15);
  }
}

TEST_P(FastVectorOps, ScaleAbsInverseAndTheNorm) {
  for (double c : {1.0, -1.0, 0.25}) {
    N_VScale(c, ref_[0], ref_[2]);
    N_VScale(c, fast_[0], fast_[2]);
    ExpectSame(2);
  }
  N_VAbs(ref_[0], ref_[1]);
  N_VAbs(fast_[0], fast_[1]);
  ExpectSame(1);
  N_VInv(ref_[3], ref_[2]);  // entries in [1, 7]: no zero
  N_VInv(fast_[3], fast_[2]);
  ExpectSame(2, 1e-15);
  const double r = N_VWrmsNorm(ref_[0], ref_[3]), f = N_VWrmsNorm(fast_[0], fast_[3]);
  EXPECT_GT(r, 0);
  EXPECT_NEAR(f, r, 1e-14 * r);
}

TEST_P(FastVectorOps, FusedOperationsAndClones) {
  N_VEnableFusedOps_Serial(fast_[0], SUNTRUE);
  N_VEnableFusedOps_Serial(ref_[0], SUNTRUE);
  InstallFastVectorOps(fast_[0]);
  // A clone carries the operations (CVODES clones its vectors from the one it is given).
  N_Vector cf = N_VClone(fast_[0]), cr = N_VClone(ref_[0]);
  EXPECT_EQ(cf->ops->nvlinearsum, fast_[0]->ops->nvlinearsum);
  EXPECT_NE(cf->ops->nvlinearsum, cr->ops->nvlinearsum);
  double a[2] = {0.5, -2};
  N_Vector yr[2] = {ref_[1], ref_[2]}, yf[2] = {fast_[1], fast_[2]};
  N_Vector zr[2] = {cr, ref_[3]}, zf[2] = {cf, fast_[3]};
  ASSERT_EQ(N_VScaleAddMulti(2, a, ref_[0], yr, zr), 0);
  ASSERT_EQ(N_VScaleAddMulti(2, a, fast_[0], yf, zf), 0);
  ExpectSame(3, 1e-15);
  for (int i = 0; i < GetParam(); ++i) EXPECT_NEAR(NV_Ith_S(cf, i), NV_Ith_S(cr, i), 1e-15 * std::abs(NV_Ith_S(cr, i)));
  double c[2] = {3, -0.5};
  N_Vector xr[2] = {ref_[1], ref_[2]}, xf[2] = {fast_[1], fast_[2]};
  ASSERT_EQ(N_VScaleVectorArray(2, c, xr, xr), 0);
  ASSERT_EQ(N_VScaleVectorArray(2, c, xf, xf), 0);
  ExpectSame(1);
  ExpectSame(2);
  N_VDestroy(cf);
  N_VDestroy(cr);
}

INSTANTIATE_TEST_SUITE_P(Lengths, FastVectorOps, ::testing::Values(1, 5, 7, 44, 61));

}  // namespace
}  // namespace gradeflow::optimizer::internal
