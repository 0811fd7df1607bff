// Small-vector operations for NVECTOR_SERIAL (small_vector_ops.hpp): the same branches and
// arithmetic as SUNDIALS' serial implementation, without its per-call overhead.
#include "solvers/small_vector_ops.hpp"

#include <cmath>

namespace pkmlab {

namespace {

inline sunindextype len(N_Vector v) { return NV_LENGTH_S(v); }
inline realtype* data(N_Vector v) { return NV_DATA_S(v); }

// y <- a x + y (the serial Vaxpy: +x and -x exactly when a is +-1).
template <sunindextype N = 0>
inline void axpy(realtype a, N_Vector x, N_Vector y) {
  const sunindextype n = N > 0 ? N : len(x);
  const realtype* xd = data(x);
  realtype* yd = data(y);
  if (a == 1.0) {
    for (sunindextype i = 0; i < n; ++i) yd[i] += xd[i];
  } else if (a == -1.0) {
    for (sunindextype i = 0; i < n; ++i) yd[i] -= xd[i];
  } else {
    for (sunindextype i = 0; i < n; ++i) yd[i] += a * xd[i];
  }
}

template <sunindextype N>
void linear_sum_n(realtype a, N_Vector x, realtype b, N_Vector y, N_Vector z);

void linear_sum(realtype a, N_Vector x, realtype b, N_Vector y, N_Vector z) {
  if (len(x) == 6) return linear_sum_n<6>(a, x, b, y, z);
  return linear_sum_n<0>(a, x, b, y, z);
}

// N > 0: the length known at compile time (the loops unroll); N = 0: len(x).
template <sunindextype N>
void linear_sum_n(realtype a, N_Vector x, realtype b, N_Vector y, N_Vector z) {
  if (b == 1.0 && z == y) return axpy<N>(a, x, y);
  if (a == 1.0 && z == x) return axpy<N>(b, y, x);
  const sunindextype n = N > 0 ? N : len(x);
  realtype* zd = data(z);
  if (a == 1.0 && b == 1.0) {  // z = x + y
    const realtype *xd = data(x), *yd = data(y);
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] + yd[i];
    return;
  }
  bool test = false;
  if ((test = (a == 1.0 && b == -1.0)) || (a == -1.0 && b == 1.0)) {  // z = v2 - v1
    const realtype* v1 = data(test ? y : x);
    const realtype* v2 = data(test ? x : y);
    for (sunindextype i = 0; i < n; ++i) zd[i] = v2[i] - v1[i];
    return;
  }
  if ((test = (a == 1.0)) || b == 1.0) {  // z = c v1 + v2
    const realtype c = test ? b : a;
    const realtype* v1 = data(test ? y : x);
    const realtype* v2 = data(test ? x : y);
    for (sunindextype i = 0; i < n; ++i) zd[i] = (c * v1[i]) + v2[i];
    return;
  }
  if ((test = (a == -1.0)) || b == -1.0) {  // z = c v1 - v2
    const realtype c = test ? b : a;
    const realtype* v1 = data(test ? y : x);
    const realtype* v2 = data(test ? x : y);
    for (sunindextype i = 0; i < n; ++i) zd[i] = (c * v1[i]) - v2[i];
    return;
  }
  const realtype *xd = data(x), *yd = data(y);
  if (a == b) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * (xd[i] + yd[i]);
    return;
  }
  if (a == -b) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * (xd[i] - yd[i]);
    return;
  }
  for (sunindextype i = 0; i < n; ++i) zd[i] = (a * xd[i]) + (b * yd[i]);
}

void set_const(realtype c, N_Vector z) {
  const sunindextype n = len(z);
  realtype* zd = data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = c;
}

void scale(realtype c, N_Vector x, N_Vector z) {
  const sunindextype n = len(x);
  realtype* zd = data(z);
  if (z == x) {
    for (sunindextype i = 0; i < n; ++i) zd[i] *= c;
    return;
  }
  const realtype* xd = data(x);
  if (c == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i];
  } else if (c == -1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = -xd[i];
  } else {
    for (sunindextype i = 0; i < n; ++i) zd[i] = c * xd[i];
  }
}

void prod(N_Vector x, N_Vector y, N_Vector z) {
  const sunindextype n = len(x);
  const realtype *xd = data(x), *yd = data(y);
  realtype* zd = data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] * yd[i];
}

void vabs(N_Vector x, N_Vector z) {
  const sunindextype n = len(x);
  const realtype* xd = data(x);
  realtype* zd = data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = std::abs(xd[i]);
}

void inv(N_Vector x, N_Vector z) {
  const sunindextype n = len(x);
  const realtype* xd = data(x);
  realtype* zd = data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = 1.0 / xd[i];
}

void add_const(N_Vector x, realtype b, N_Vector z) {
  const sunindextype n = len(x);
  const realtype* xd = data(x);
  realtype* zd = data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] + b;
}

realtype wsqrsum(N_Vector x, N_Vector w) {
  const sunindextype n = len(x);
  const realtype *xd = data(x), *wd = data(w);
  realtype sum = 0.0;
  for (sunindextype i = 0; i < n; ++i) {
    const realtype p = xd[i] * wd[i];
    sum += p * p;
  }
  return sum;
}

realtype wrms_norm(N_Vector x, N_Vector w) {
  return std::sqrt(wsqrsum(x, w) / static_cast<realtype>(len(x)));
}

realtype max_norm(N_Vector x) {
  const sunindextype n = len(x);
  const realtype* xd = data(x);
  realtype m = 0.0;
  for (sunindextype i = 0; i < n; ++i)
    if (std::abs(xd[i]) > m) m = std::abs(xd[i]);
  return m;
}

int linear_combination(int nvec, realtype* c, N_Vector* X, N_Vector z) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    scale(c[0], X[0], z);
    return 0;
  }
  if (nvec == 2) {
    linear_sum(c[0], X[0], c[1], X[1], z);
    return 0;
  }
  const sunindextype n = len(z);
  realtype* zd = data(z);
  if (X[0] == z) {
    if (c[0] != 1.0)
      for (sunindextype j = 0; j < n; ++j) zd[j] *= c[0];
  } else {
    const realtype* xd = data(X[0]);
    for (sunindextype j = 0; j < n; ++j) zd[j] = c[0] * xd[j];
  }
  for (int i = 1; i < nvec; ++i) {
    const realtype* xd = data(X[i]);
    const realtype ci = c[i];
    for (sunindextype j = 0; j < n; ++j) zd[j] += ci * xd[j];
  }
  return 0;
}

int scale_add_multi(int nvec, realtype* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    linear_sum(a[0], x, 1.0, Y[0], Z[0]);
    return 0;
  }
  const sunindextype n = len(x);
  const realtype* xd = data(x);
  for (int i = 0; i < nvec; ++i) {
    realtype* zd = data(Z[i]);
    const realtype ai = a[i];
    if (Y == Z) {
      for (sunindextype j = 0; j < n; ++j) zd[j] += ai * xd[j];
    } else {
      const realtype* yd = data(Y[i]);
      for (sunindextype j = 0; j < n; ++j) zd[j] = ai * xd[j] + yd[j];
    }
  }
  return 0;
}

}  // namespace

bool use_small_vector_ops(N_Vector v) {
  if (v == nullptr || v->ops == nullptr || N_VGetVectorID(v) != SUNDIALS_NVEC_SERIAL) return false;
  N_Vector_Ops o = v->ops;
  o->nvlinearsum = &linear_sum;
  o->nvconst = &set_const;
  o->nvscale = &scale;
  o->nvprod = &prod;
  o->nvabs = &vabs;
  o->nvinv = &inv;
  o->nvaddconst = &add_const;
  o->nvmaxnorm = &max_norm;
  o->nvwrmsnorm = &wrms_norm;
  o->nvwsqrsumlocal = &wsqrsum;
  o->nvlinearcombination = &linear_combination;
  o->nvscaleaddmulti = &scale_add_multi;
  return true;
}

}  // namespace pkmlab
