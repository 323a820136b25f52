// Packs of W doubles (GCC/Clang vector extension) with the functions of model/real.h, so the
// model laws (written once over a real type T) run on W interactions at a time: D4 (SSE2 and
// AVX2 builds) and D8 (AVX-512 builds). Every operation is the IEEE operation of each lane (no
// FMA: -ffp-contract=off; Sqrt is the correctly rounded square root), so a lane gives the same
// bits as the scalar law on every instruction set. CPU only (never seen by nvcc).
//
// Sqrt loops over the lanes; with -fno-math-errno (set for solver/backend/cpu) the compiler
// turns it into one vector square root.
//
// Masks. A 4-wide mask is a vector of all-ones/zero lanes. GCC 12 scalarises 8-wide vector
// masks that are combined with & | ~ (one compare and branch per lane), so the 8-wide mask is
// AVX-512's own 8-bit mask, made and used by AVX-512 instructions: the D8 compares and Select
// carry target("avx512f") and can only be used inside functions built for AVX-512 (the
// kernels.cc AVX-512 kernels; tests check __builtin_cpu_supports first).
#pragma once

#include <immintrin.h>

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
template <>
struct MPack<8> {
  __mmask8 m;
  bool Any() const { return m != 0; }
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

// 8-wide masks (see the file comment). _CMP_*_OQ: ordered, quiet, as the C++ operators.
#define BPMCAL_AVX512 __attribute__((target("avx512f,avx512dq,avx512vl")))
#define BPMCAL_CMP8(op, pred)                                           \
  BPMCAL_AVX512 inline MPack<8> operator op(DPack<8> a, DPack<8> b) {   \
    return {_mm512_cmp_pd_mask(__m512d(a.v), __m512d(b.v), pred)};      \
  }                                                                     \
  BPMCAL_AVX512 inline MPack<8> operator op(DPack<8> a, double b) {     \
    return {_mm512_cmp_pd_mask(__m512d(a.v), _mm512_set1_pd(b), pred)}; \
  }
BPMCAL_CMP8(<, _CMP_LT_OQ)
BPMCAL_CMP8(>, _CMP_GT_OQ)
BPMCAL_CMP8(<=, _CMP_LE_OQ)
BPMCAL_CMP8(>=, _CMP_GE_OQ)
BPMCAL_CMP8(==, _CMP_EQ_OQ)
#undef BPMCAL_CMP8
BPMCAL_AVX512 inline DPack<8> Select(MPack<8> c, DPack<8> a, DPack<8> b) {
  return DPack<8>(DPack<8>::Raw(_mm512_mask_blend_pd(c.m, __m512d(b.v), __m512d(a.v))));
}
inline MPack<8> And(MPack<8> a, MPack<8> b) { return {static_cast<__mmask8>(a.m & b.m)}; }
inline MPack<8> Or(MPack<8> a, MPack<8> b) { return {static_cast<__mmask8>(a.m | b.m)}; }
inline MPack<8> Not(MPack<8> a) { return {static_cast<__mmask8>(~a.m)}; }
#undef BPMCAL_AVX512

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
// Lane l of a mask is set.
template <int W>
inline bool LaneOn(MPack<W> m, int l) {
  return m.v[l] != 0;
}
inline bool LaneOn(MPack<8> m, int l) { return ((m.m >> l) & 1) != 0; }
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
