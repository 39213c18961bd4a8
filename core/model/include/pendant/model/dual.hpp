// Forward-mode dual numbers with a fixed number of directions: value v and derivatives d[0..N-1].
//
// The model's functions are templated on the scalar (pendulum.hpp), so evaluating them on Dual<N>
// gives their value and N directional derivatives in one pass, exact to rounding. It does what
// Eigen::AutoDiffScalar with a fixed-size derivative vector does, without the expression object
// Eigen's scalar builds per operation: a plain array the compiler unrolls (several times faster
// for the EKF's Jacobians; bench/estimation). Eigen's AutoDiffScalar stays the reference the
// tests compare against (PendulumModel::f_jacobians).
//
// Only what the model and Eigen's fixed-size products and LLT use is defined: + - * /, sqrt, sin,
// cos, abs and the comparisons (on the value). No allocation; every operation is noexcept.
#pragma once

#include <Eigen/Core>

#include <cmath>

// For a function that evaluates the model on Dual numbers: inline every call in it. The model's
// code on Dual<N> is hundreds of small Eigen functor calls (a product, a sum) that GCC otherwise
// leaves as calls, at about four times the cost.
#if defined(__GNUC__)
#define PENDANT_FLATTEN [[gnu::flatten]]
#else
#define PENDANT_FLATTEN
#endif

namespace pendant::model {

template <int N>
struct Dual {
  double v = 0.0;
  double d[N] = {};

  constexpr Dual() noexcept = default;
  // Implicit from double, as Eigen's scalars need (S(0), S(1), mixed arithmetic by promotion).
  constexpr Dual(double value) noexcept : v(value) {}  // NOLINT(google-explicit-constructor)
  /// The independent variable `direction`: value `value`, derivative 1 along it.
  static constexpr Dual variable(double value, int direction) noexcept {
    Dual x(value);
    x.d[direction] = 1.0;
    return x;
  }

  constexpr Dual& operator+=(const Dual& b) noexcept {
    v += b.v;
    for (int i = 0; i < N; ++i) d[i] += b.d[i];
    return *this;
  }
  constexpr Dual& operator-=(const Dual& b) noexcept {
    v -= b.v;
    for (int i = 0; i < N; ++i) d[i] -= b.d[i];
    return *this;
  }
  constexpr Dual& operator*=(const Dual& b) noexcept {
    for (int i = 0; i < N; ++i) d[i] = d[i] * b.v + v * b.d[i];
    v *= b.v;
    return *this;
  }
  constexpr Dual& operator/=(const Dual& b) noexcept {
    const double inv = 1.0 / b.v;
    v *= inv;
    for (int i = 0; i < N; ++i) d[i] = (d[i] - v * b.d[i]) * inv;
    return *this;
  }
};

template <int N>
constexpr Dual<N> operator+(Dual<N> a, const Dual<N>& b) noexcept {
  return a += b;
}
template <int N>
constexpr Dual<N> operator-(Dual<N> a, const Dual<N>& b) noexcept {
  return a -= b;
}
template <int N>
constexpr Dual<N> operator*(Dual<N> a, const Dual<N>& b) noexcept {
  return a *= b;
}
template <int N>
constexpr Dual<N> operator/(Dual<N> a, const Dual<N>& b) noexcept {
  return a /= b;
}
template <int N>
constexpr Dual<N> operator-(Dual<N> a) noexcept {
  a.v = -a.v;
  for (int i = 0; i < N; ++i) a.d[i] = -a.d[i];
  return a;
}
template <int N>
constexpr Dual<N> operator+(const Dual<N>& a) noexcept {
  return a;
}
// With a double: cheaper than promoting it (no derivative products).
template <int N>
constexpr Dual<N> operator*(Dual<N> a, double b) noexcept {
  a.v *= b;
  for (int i = 0; i < N; ++i) a.d[i] *= b;
  return a;
}
template <int N>
constexpr Dual<N> operator*(double a, Dual<N> b) noexcept {
  return b * a;
}
template <int N>
constexpr Dual<N> operator+(Dual<N> a, double b) noexcept {
  a.v += b;
  return a;
}
template <int N>
constexpr Dual<N> operator+(double a, Dual<N> b) noexcept {
  b.v += a;
  return b;
}
template <int N>
constexpr Dual<N> operator-(Dual<N> a, double b) noexcept {
  a.v -= b;
  return a;
}
template <int N>
constexpr Dual<N> operator-(double a, const Dual<N>& b) noexcept {
  return -b + a;
}
template <int N>
constexpr Dual<N> operator/(Dual<N> a, double b) noexcept {
  return a * (1.0 / b);
}
template <int N>
constexpr Dual<N> operator/(double a, const Dual<N>& b) noexcept {
  return Dual<N>(a) / b;
}

template <int N>
constexpr bool operator<(const Dual<N>& a, const Dual<N>& b) noexcept {
  return a.v < b.v;
}
template <int N>
constexpr bool operator<=(const Dual<N>& a, const Dual<N>& b) noexcept {
  return a.v <= b.v;
}
template <int N>
constexpr bool operator>(const Dual<N>& a, const Dual<N>& b) noexcept {
  return a.v > b.v;
}
template <int N>
constexpr bool operator>=(const Dual<N>& a, const Dual<N>& b) noexcept {
  return a.v >= b.v;
}
template <int N>
constexpr bool operator==(const Dual<N>& a, const Dual<N>& b) noexcept {
  return a.v == b.v;
}

// Found by argument-dependent lookup from the model's `using std::sin; sin(a)`.
template <int N>
Dual<N> sin(const Dual<N>& a) noexcept {
  Dual<N> r(std::sin(a.v));
  const double c = std::cos(a.v);
  for (int i = 0; i < N; ++i) r.d[i] = c * a.d[i];
  return r;
}
template <int N>
Dual<N> cos(const Dual<N>& a) noexcept {
  Dual<N> r(std::cos(a.v));
  const double s = -std::sin(a.v);
  for (int i = 0; i < N; ++i) r.d[i] = s * a.d[i];
  return r;
}
template <int N>
Dual<N> sqrt(const Dual<N>& a) noexcept {
  Dual<N> r(std::sqrt(a.v));
  const double k = 0.5 / r.v;
  for (int i = 0; i < N; ++i) r.d[i] = k * a.d[i];
  return r;
}
template <int N>
Dual<N> abs(const Dual<N>& a) noexcept {
  return a.v < 0.0 ? -a : a;
}
template <int N>
bool isfinite(const Dual<N>& a) noexcept {
  bool finite = std::isfinite(a.v);
  for (int i = 0; i < N; ++i) finite = finite && std::isfinite(a.d[i]);
  return finite;
}

}  // namespace pendant::model

namespace Eigen {
template <int N>
struct NumTraits<pendant::model::Dual<N>> : GenericNumTraits<double> {
  using Real = pendant::model::Dual<N>;
  using NonInteger = pendant::model::Dual<N>;
  using Nested = pendant::model::Dual<N>;
  using Literal = double;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = N + 1,
    AddCost = N + 1,
    MulCost = 2 * N + 1,
  };
  static inline Real epsilon() { return Real(NumTraits<double>::epsilon()); }
  static inline Real dummy_precision() { return Real(NumTraits<double>::dummy_precision()); }
  static inline Real highest() { return Real(NumTraits<double>::highest()); }
  static inline Real lowest() { return Real(NumTraits<double>::lowest()); }
  static inline int digits10() { return NumTraits<double>::digits10(); }
};
// Products of a Dual matrix with a double matrix (e.g. u.cast is not needed for J^T u).
template <int N, typename BinaryOp>
struct ScalarBinaryOpTraits<pendant::model::Dual<N>, double, BinaryOp> {
  using ReturnType = pendant::model::Dual<N>;
};
template <int N, typename BinaryOp>
struct ScalarBinaryOpTraits<double, pendant::model::Dual<N>, BinaryOp> {
  using ReturnType = pendant::model::Dual<N>;
};
}  // namespace Eigen
