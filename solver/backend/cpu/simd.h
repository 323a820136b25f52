// Packs of W doubles (GCC/Clang vector extension) with the functions of model/real.h, so the
// model laws (written once over a real type T) run on W interactions at a time: D4 (SSE2 and
// AVX2 builds) and D8 (AVX-512 builds). Every operation is the IEEE operation of each lane (no
// FMA: -ffp-contract=off; Sqrt is the correctly rounded square root), so a lane gives the same
// bits as the scalar law on every instruction set. CPU only (never seen by nvcc).
//
// Sqrt loops over the lanes; with -fno-math-errno (set for solver/backend/cpu) the compiler
// turns it into one vector square root.
#pragma once

#include <cmath>
#include <cstring>

namespace bpmcal {

// The raw vector types of each width (a dependent vector_size would be applied too late for
// the constructors' overloads).
template <int W>
struct PackRaw;
template <>
struct PackRaw<4> {
  typedef double D __attribute__((vector_size(32)));
  typedef long long M __attribute__((vector_size(32)));
};
template <>
struct PackRaw<8> {
  typedef double D __attribute__((vector_size(64)));
  typedef long long M __attribute__((vector_size(64)));
};

template <int W>
struct DPack {
  static constexpr int kWidth = W;
  using Raw = typename PackRaw<W>::D;
  Raw v;
  DPack() = default;
  DPack(double s) {  // NOLINT: broadcast, as a scalar literal in a law
    for (int l = 0; l < W; ++l) v[l] = s;
  }
  explicit DPack(Raw r) : v(r) {}
  static DPack Load(const double* p) {
    DPack r;
    std::memcpy(&r.v, p, sizeof(r.v));
    return r;
  }
  void Store(double* p) const { std::memcpy(p, &v, sizeof(v)); }
};
template <int W>
struct MPack {
  using Raw = typename PackRaw<W>::M;
  Raw v;
  bool Any() const {
    long long a = 0;
    for (int l = 0; l < W; ++l) a |= v[l];
    return a != 0;
  }
};
using D4 = DPack<4>;
using M4 = MPack<4>;
using D8 = DPack<8>;
using M8 = MPack<8>;

template <int W>
inline DPack<W> operator+(DPack<W> a, DPack<W> b) {
  return DPack<W>(a.v + b.v);
}
template <int W>
inline DPack<W> operator-(DPack<W> a, DPack<W> b) {
  return DPack<W>(a.v - b.v);
}
template <int W>
inline DPack<W> operator*(DPack<W> a, DPack<W> b) {
  return DPack<W>(a.v * b.v);
}
template <int W>
inline DPack<W> operator/(DPack<W> a, DPack<W> b) {
  return DPack<W>(a.v / b.v);
}
template <int W>
inline DPack<W> operator-(DPack<W> a) {
  return DPack<W>(-a.v);
}
template <int W>
inline DPack<W> operator+(double a, DPack<W> b) {
  return DPack<W>(a + b.v);
}
template <int W>
inline DPack<W> operator+(DPack<W> a, double b) {
  return DPack<W>(a.v + b);
}
template <int W>
inline DPack<W> operator-(double a, DPack<W> b) {
  return DPack<W>(a - b.v);
}
template <int W>
inline DPack<W> operator-(DPack<W> a, double b) {
  return DPack<W>(a.v - b);
}
template <int W>
inline DPack<W> operator*(double a, DPack<W> b) {
  return DPack<W>(a * b.v);
}
template <int W>
inline DPack<W> operator*(DPack<W> a, double b) {
  return DPack<W>(a.v * b);
}
template <int W>
inline DPack<W> operator/(double a, DPack<W> b) {
  return DPack<W>(a / b.v);
}
template <int W>
inline DPack<W> operator/(DPack<W> a, double b) {
  return DPack<W>(a.v / b);
}
template <int W>
inline MPack<W> operator<(DPack<W> a, DPack<W> b) {
  return {a.v < b.v};
}
template <int W>
inline MPack<W> operator>(DPack<W> a, DPack<W> b) {
  return {a.v > b.v};
}
template <int W>
inline MPack<W> operator<=(DPack<W> a, DPack<W> b) {
  return {a.v <= b.v};
}
template <int W>
inline MPack<W> operator>=(DPack<W> a, DPack<W> b) {
  return {a.v >= b.v};
}
template <int W>
inline MPack<W> operator==(DPack<W> a, DPack<W> b) {
  return {a.v == b.v};
}
template <int W>
inline MPack<W> operator<(DPack<W> a, double b) {
  return {a.v < b};
}
template <int W>
inline MPack<W> operator>(DPack<W> a, double b) {
  return {a.v > b};
}
template <int W>
inline MPack<W> operator<=(DPack<W> a, double b) {
  return {a.v <= b};
}
template <int W>
inline MPack<W> operator>=(DPack<W> a, double b) {
  return {a.v >= b};
}
template <int W>
inline MPack<W> operator==(DPack<W> a, double b) {
  return {a.v == b};
}

template <int W>
inline DPack<W> Select(MPack<W> c, DPack<W> a, DPack<W> b) {
  return DPack<W>(c.v ? a.v : b.v);
}
template <int W>
inline MPack<W> And(MPack<W> a, MPack<W> b) {
  return {a.v & b.v};
}
template <int W>
inline MPack<W> Or(MPack<W> a, MPack<W> b) {
  return {a.v | b.v};
}
template <int W>
inline MPack<W> Not(MPack<W> a) {
  return {~a.v};
}
template <int W>
inline DPack<W> Sqrt(DPack<W> a) {
  DPack<W> r;
  for (int l = 0; l < W; ++l) r.v[l] = std::sqrt(a.v[l]);
  return r;
}
template <int W>
inline DPack<W> Abs(DPack<W> a) {
  DPack<W> r;
  for (int l = 0; l < W; ++l) r.v[l] = std::fabs(a.v[l]);
  return r;
}

}  // namespace bpmcal
