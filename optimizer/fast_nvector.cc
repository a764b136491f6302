#include "optimizer/fast_nvector.h"

#include <Eigen/Core>
#include <cmath>

namespace gradeflow::optimizer::internal {

namespace {

using Map = Eigen::Map<Eigen::VectorXd>;

Map Of(N_Vector v) { return {NV_DATA_S(v), NV_LENGTH_S(v)}; }

void LinearSum(double a, N_Vector x, double b, N_Vector y, N_Vector z) {
  Map zz = Of(z);
  if (b == 1) zz = a * Of(x) + Of(y);
  else if (a == 1) zz = Of(x) + b * Of(y);
  else zz = a * Of(x) + b * Of(y);
}

void Scale(double c, N_Vector x, N_Vector z) {
  if (c == 1) Of(z) = Of(x);
  else Of(z) = c * Of(x);
}

void Abs(N_Vector x, N_Vector z) { Of(z) = Of(x).cwiseAbs(); }

void Inv(N_Vector x, N_Vector z) { Of(z) = Of(x).cwiseInverse(); }

double WrmsNorm(N_Vector x, N_Vector w) {
  const Map xx = Of(x);
  return std::sqrt(xx.cwiseProduct(Of(w)).squaredNorm() / static_cast<double>(xx.size()));
}

int ScaleAddMulti(int nvec, double* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  const Map xx = Of(x);
  for (int i = 0; i < nvec; ++i) {
    Map zz = Of(Z[i]);
    zz = a[i] * xx + Of(Y[i]);
  }
  return 0;
}

int ScaleVectorArray(int nvec, double* c, N_Vector* X, N_Vector* Z) {
  for (int i = 0; i < nvec; ++i) {
    Map zz = Of(Z[i]);
    zz = c[i] * Of(X[i]);
  }
  return 0;
}

}  // namespace

void InstallFastVectorOps(N_Vector v) {
  v->ops->nvlinearsum = LinearSum;
  v->ops->nvscale = Scale;
  v->ops->nvabs = Abs;
  v->ops->nvinv = Inv;
  v->ops->nvwrmsnorm = WrmsNorm;
  v->ops->nvscaleaddmulti = ScaleAddMulti;
  v->ops->nvscalevectorarray = ScaleVectorArray;
}

}  // namespace gradeflow::optimizer::internal
