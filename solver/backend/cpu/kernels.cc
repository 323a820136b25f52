// The SIMD load kernels of the CPU backend: the bond law on packs of bonds, the contact law on
// packs of listed particle pairs and of touching particle–wall pairs, and the per-particle sums,
// each built for three instruction sets (SSE2 and AVX2 with 4-wide packs, AVX-512 with 8-wide
// packs; simd.h).
//
// Bits. The laws are the shared solver/model/ templates (BeamBondT, HertzMindlinContactT),
// branch-free, so a lane performs exactly the scalar law's IEEE operations (no FMA:
// -ffp-contract=off; the correctly rounded vector square root): every instruction set and the
// scalar law (the CUDA backend) give the same bits. tests/physics/kernel_isa_test.cc runs
// whole scenes on each and compares them bit for bit.
//
// Contacts. Listed particle pairs are processed in list order, a whole pack at a time, from the
// per-pair arrays (indices, radii, r*, m*, springs: structure of arrays, padded to whole
// packs): the touching test (SpheresTouchT) is a lane mask, the law runs on every lane, and
// the halves and springs are stored as whole packs, zero where the pair does not touch (about
// 10 % of the list: the law on them costs less than copying the touching pairs into columns).
// Particle–wall candidates, most of which do not touch, are filtered first and copied into
// columns (WallChunk).
//
// Half-loads and sums. Every interaction writes its loads into 64-byte rows of CpuSystem::half_
// (force, moment, two zero pads): the 8-wide kernels transpose a pack into 8 rows
// (StoreRows8), the 4-wide ones with generic shuffles (StoreRows4). Each particle's sum in its
// fixed order (SumRange) then adds one whole row per entry: one load and one vector addition
// instead of six loads and six scalar additions. Measured (docs/performance.md): the sums went
// from 15-17 % of the compaction's CPU time to 10 %.
//
// flatten: the law is inlined whole into each instruction set's function, so the packs stay in
// registers and every inlined helper is compiled for that function's target.
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "solver/backend/cpu/simd.h"
#include "solver/backend/cpu/system.h"
#include "solver/model/bond.h"
#include "solver/model/contact.h"
#include "solver/model/integrator.h"
#include "solver/model/kinematics.h"

namespace bpmcal {
namespace {

std::atomic<CpuKernelIsa> g_requested_isa{CpuKernelIsa::kAuto};

CpuKernelIsa BestSupported() {
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
      __builtin_cpu_supports("avx512vl")) {
    return CpuKernelIsa::kAvx512;
  }
  if (__builtin_cpu_supports("avx2")) return CpuKernelIsa::kAvx2;
  return CpuKernelIsa::kBaseline;
}

// Columns of the wall pass (kPairChunk touching pairs at most, plus a pack of padding).
enum WallColumn {
  kNx,
  kNy,
  kNz,
  kXi,
  kRi,
  kMi,
  kVix,
  kViy,
  kViz,
  kWix,
  kWiy,
  kWiz,
  kVjx,
  kVjy,
  kVjz,
  kSx,
  kSy,
  kSz,
  kColumns
};

}  // namespace

void SetCpuKernelIsa(CpuKernelIsa isa) { g_requested_isa.store(isa); }

CpuKernelIsa ResolvedCpuKernelIsa() {
  const CpuKernelIsa best = BestSupported();
  const CpuKernelIsa want = g_requested_isa.load();
  if (want == CpuKernelIsa::kAuto) return best;
  return static_cast<std::uint8_t>(want) <= static_cast<std::uint8_t>(best) ? want : best;
}

const char* CpuKernelIsaName(CpuKernelIsa isa) {
  switch (isa) {
    case CpuKernelIsa::kBaseline:
      return "baseline";
    case CpuKernelIsa::kAvx2:
      return "avx2";
    case CpuKernelIsa::kAvx512:
      return "avx512";
    case CpuKernelIsa::kAuto:
      break;
  }
  return "auto";
}

struct CpuKernels {
  static constexpr std::size_t kChunk = CpuSystem::kPairChunk;
  static constexpr std::size_t kStride = kChunk + 8;  // room for one padded pack of 8

  // Lane l of a pack of contact constants: one pair's constants.
  template <class P>
  static void SetLane(ContactParamsT<P>& p, int l, const ContactParams& q) {
    p.e_star.v[l] = q.e_star;
    p.g_star.v[l] = q.g_star;
    p.alpha.v[l] = q.alpha;
    p.sqrt_kt_kn.v[l] = q.sqrt_kt_kn;
    p.mu_s.v[l] = q.mu_s;
    p.mu_r.v[l] = q.mu_r;
  }
  template <class P>
  static V3Generic<P> Gather(const std::vector<Vec3>& a, const std::uint32_t* idx) {
    V3Generic<P> r;
    for (int l = 0; l < P::kWidth; ++l) {
      const Vec3& p = a[idx[l]];
      r.x.v[l] = p.x;
      r.y.v[l] = p.y;
      r.z.v[l] = p.z;
    }
    return r;
  }
  // GCC 12 warns about the deliberately undefined upper halves inside its own intrinsics
  // (avx512fintrin.h, a known false positive).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
  // 8 lanes: one masked 3-double load per lane and an 8 x 4 transpose (19 instructions
  // instead of ~70 lane inserts; the masked load never touches memory past the Vec3).
  __attribute__((target("avx512f,avx512dq,avx512vl"))) static V3Generic<D8> Gather8(
      const std::vector<Vec3>& a, const std::uint32_t* idx) {
    static_assert(sizeof(Vec3) == 3 * sizeof(double));
    const double* base = &a[0].x;
#define row(l) _mm256_maskz_loadu_pd(0x7, base + 3 * std::size_t{idx[l]})
    // z0 = [l0 | l2], z1 = [l1 | l3], z2 = [l4 | l6], z3 = [l5 | l7], each lane (x, y, z, 0).
    const __m512d z0 = _mm512_insertf64x4(_mm512_castpd256_pd512(row(0)), row(2), 1);
    const __m512d z1 = _mm512_insertf64x4(_mm512_castpd256_pd512(row(1)), row(3), 1);
    const __m512d z2 = _mm512_insertf64x4(_mm512_castpd256_pd512(row(4)), row(6), 1);
    const __m512d z3 = _mm512_insertf64x4(_mm512_castpd256_pd512(row(5)), row(7), 1);
#undef row
    const __m512d t0 = _mm512_unpacklo_pd(z0, z1);  // x0 x1 z0 z1 x2 x3 z2 z3
    const __m512d t1 = _mm512_unpackhi_pd(z0, z1);  // y0 y1 0 0 y2 y3 0 0
    const __m512d t2 = _mm512_unpacklo_pd(z2, z3);  // x4 x5 z4 z5 x6 x7 z6 z7
    const __m512d t3 = _mm512_unpackhi_pd(z2, z3);  // y4 y5 0 0 y6 y7 0 0
    return {D8(D8::Raw(_mm512_shuffle_f64x2(t0, t2, 0x88))),
            D8(D8::Raw(_mm512_shuffle_f64x2(t1, t3, 0x88))),
            D8(D8::Raw(_mm512_shuffle_f64x2(t0, t2, 0xDD)))};
  }
#pragma GCC diagnostic pop
  template <class P>
  static V3Generic<P> GatherPack(const std::vector<Vec3>& a, const std::uint32_t* idx) {
    if constexpr (P::kWidth == 8) {
      return Gather8(a, idx);
    } else {
      return Gather<P>(a, idx);
    }
  }

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
  // Rows dst[0 .. 7] = (a0[l], .., a5[l], 0, 0): an 8 x 8 transpose (22 shuffles) and 8 whole
  // row stores.
  __attribute__((target("avx512f,avx512dq,avx512vl"))) static void StoreRows8(
      CpuSystem::HalfRow* dst, D8 a0, D8 a1, D8 a2, D8 a3, D8 a4, D8 a5) {
    const __m512d zero = _mm512_setzero_pd();
    // t: pairs of rows interleaved per 128-bit lane (lanes 0 2 4 6 / 1 3 5 7).
    const __m512d t0 = _mm512_unpacklo_pd(__m512d(a0.v), __m512d(a1.v));
    const __m512d t1 = _mm512_unpackhi_pd(__m512d(a0.v), __m512d(a1.v));
    const __m512d t2 = _mm512_unpacklo_pd(__m512d(a2.v), __m512d(a3.v));
    const __m512d t3 = _mm512_unpackhi_pd(__m512d(a2.v), __m512d(a3.v));
    const __m512d t4 = _mm512_unpacklo_pd(__m512d(a4.v), __m512d(a5.v));
    const __m512d t5 = _mm512_unpackhi_pd(__m512d(a4.v), __m512d(a5.v));
    // u: 128-bit blocks of lanes (0, 4), (2, 6), (1, 5), (3, 7) for columns 0-3 and 4-7.
    const __m512d u0 = _mm512_shuffle_f64x2(t0, t2, 0x88), u1 = _mm512_shuffle_f64x2(t0, t2, 0xDD);
    const __m512d u2 = _mm512_shuffle_f64x2(t1, t3, 0x88), u3 = _mm512_shuffle_f64x2(t1, t3, 0xDD);
    const __m512d u4 = _mm512_shuffle_f64x2(t4, zero, 0x88);
    const __m512d u5 = _mm512_shuffle_f64x2(t4, zero, 0xDD);
    const __m512d u6 = _mm512_shuffle_f64x2(t5, zero, 0x88);
    const __m512d u7 = _mm512_shuffle_f64x2(t5, zero, 0xDD);
    double* d = &dst[0].f[0];
    _mm512_store_pd(d + 0, _mm512_shuffle_f64x2(u0, u4, 0x88));   // lane 0
    _mm512_store_pd(d + 32, _mm512_shuffle_f64x2(u0, u4, 0xDD));  // lane 4
    _mm512_store_pd(d + 16, _mm512_shuffle_f64x2(u1, u5, 0x88));  // lane 2
    _mm512_store_pd(d + 48, _mm512_shuffle_f64x2(u1, u5, 0xDD));  // lane 6
    _mm512_store_pd(d + 8, _mm512_shuffle_f64x2(u2, u6, 0x88));   // lane 1
    _mm512_store_pd(d + 40, _mm512_shuffle_f64x2(u2, u6, 0xDD));  // lane 5
    _mm512_store_pd(d + 24, _mm512_shuffle_f64x2(u3, u7, 0x88));  // lane 3
    _mm512_store_pd(d + 56, _mm512_shuffle_f64x2(u3, u7, 0xDD));  // lane 7
  }
#pragma GCC diagnostic pop
  // 4 lanes: two 4 x 4 transposes with generic shuffles (SSE2 or AVX2 code, as the caller's
  // target), each row stored as two halves of 4.
  static void StoreRows4(CpuSystem::HalfRow* dst, D4 a0, D4 a1, D4 a2, D4 a3, D4 a4, D4 a5) {
    using R = D4::Raw;
    using I = PackRaw<4>::M;
    const R zero = {0.0, 0.0, 0.0, 0.0};
    const I even = {0, 4, 2, 6}, odd = {1, 5, 3, 7}, low = {0, 1, 4, 5}, high = {2, 3, 6, 7};
    const R t0 = __builtin_shuffle(a0.v, a1.v, even), t1 = __builtin_shuffle(a0.v, a1.v, odd);
    const R t2 = __builtin_shuffle(a2.v, a3.v, even), t3 = __builtin_shuffle(a2.v, a3.v, odd);
    const R t4 = __builtin_shuffle(a4.v, a5.v, even), t5 = __builtin_shuffle(a4.v, a5.v, odd);
    auto row = [&](int l, R lo, R hi) {  // straight to the row (a local array spilled)
      char* p = reinterpret_cast<char*>(&dst[l]);
      std::memcpy(p, &lo, sizeof(lo));
      std::memcpy(p + sizeof(lo), &hi, sizeof(hi));
    };
    row(0, __builtin_shuffle(t0, t2, low), __builtin_shuffle(t4, zero, low));
    row(1, __builtin_shuffle(t1, t3, low), __builtin_shuffle(t5, zero, low));
    row(2, __builtin_shuffle(t0, t2, high), __builtin_shuffle(t4, zero, high));
    row(3, __builtin_shuffle(t1, t3, high), __builtin_shuffle(t5, zero, high));
  }
  // Rows dst[0 .. W − 1] = (f, m, 0, 0) of each lane.
  template <class P>
  static void StoreRows(CpuSystem::HalfRow* dst, const V3Generic<P>& f, const V3Generic<P>& m) {
    if constexpr (P::kWidth == 8) {
      StoreRows8(dst, f.x, f.y, f.z, m.x, m.y, m.z);
    } else {
      StoreRows4(dst, f.x, f.y, f.z, m.x, m.y, m.z);
    }
  }
  // Half-loads of W interactions: force f and moment mi on their i at h_i .. h_i + W − 1, −f and
  // mj on their j at h_j ...
  template <class P>
  static void StoreHalves(CpuSystem& s, std::size_t h_i, std::size_t h_j, const V3Generic<P>& f,
                          const V3Generic<P>& mi, const V3Generic<P>& mj) {
    StoreRows<P>(&s.half_[h_i], f, mi);
    StoreRows<P>(&s.half_[h_j], -f, mj);
  }

  // Particles 2 q0 .. 2 q1 − 1: each particle's rows added in its incidence order, two
  // particles at a time (their chains of dependent additions interleaved, each in its own
  // order, so the bits are those of one particle at a time), one whole row per addition (the
  // pads stay +0). The accumulators start at +0 as the scalar Vec3 sums did: every lane adds
  // exactly the values in exactly the order of those sums.
  // A particle's running sum of rows: one 8-wide vector (AVX-512) or two 4-wide ones.
  struct RowSum8 {
    typedef double Row __attribute__((vector_size(64)));
    Row a = {};  // +0
    void Add(const CpuSystem::HalfRow& r) {
      Row x;
      std::memcpy(&x, &r, sizeof(x));
      a += x;
    }
    double operator[](int k) const { return a[k]; }
  };
  struct RowSum4 {
    typedef double Half __attribute__((vector_size(32)));
    Half lo = {}, hi = {};  // +0
    void Add(const CpuSystem::HalfRow& r) {
      Half x, y;
      const char* p = reinterpret_cast<const char*>(&r);
      std::memcpy(&x, p, sizeof(x));
      std::memcpy(&y, p + sizeof(x), sizeof(y));
      lo += x;
      hi += y;
    }
    double operator[](int k) const { return k < 4 ? lo[k] : hi[k - 4]; }
  };
  template <bool kWide>
  static void SumRange(CpuSystem& s, std::size_t q0, std::size_t q1) {
    using Acc = std::conditional_t<kWide, RowSum8, RowSum4>;
    const std::uint32_t* inc = s.inc_.data();
    const std::uint32_t* start = s.inc_start_.data();
    const CpuSystem::HalfRow* rows = s.half_.data();
    const std::size_t n = s.x_.size();
    auto add = [&](std::uint32_t e, Acc* acc) { acc->Add(rows[inc[e]]); };
    auto finish = [&](std::size_t i, const Acc& acc) {
      Vec3 f{acc[0], acc[1], acc[2]}, m{acc[3], acc[4], acc[5]};
      AddExternalLoad(s.motion_[i], s.external_f_[i], s.external_m_[i], &f, &m);
      s.f_[i] = f;
      s.m_[i] = m;
    };
    for (std::size_t q = q0; q < q1; ++q) {
      const std::size_t a = 2 * q, b = std::min(a + 1, n - 1);  // b == a: n odd, the last one
      std::uint32_t ea = start[a], eb = start[b];
      const std::uint32_t ea_end = start[a + 1], eb_end = start[b + 1];
      Acc acc_a, acc_b;
      if (b != a) {
        for (; ea < ea_end && eb < eb_end; ++ea, ++eb) {
          add(ea, &acc_a);
          add(eb, &acc_b);
        }
        for (; eb < eb_end; ++eb) add(eb, &acc_b);
        finish(b, acc_b);
      }
      for (; ea < ea_end; ++ea) add(ea, &acc_a);
      finish(a, acc_a);
    }
  }

  // Bonds b0 .. b0 + W − 1. True if a bond's state changed.
  template <class P>
  static bool BondPack(CpuSystem& s, std::size_t b0) {
    const std::uint32_t* pi = &s.bond_pi_[b0];
    const std::uint32_t* pj = &s.bond_pj_[b0];
    CpuSystem::BondArrays& a = s.bond_;
    auto load3 = [&](const std::vector<double>& x, const std::vector<double>& y,
                     const std::vector<double>& z) {
      return V3Generic<P>{P::Load(&x[b0]), P::Load(&y[b0]), P::Load(&z[b0])};
    };
    BondShapeT<P> sh;
    sh.l0 = P::Load(&a.l0[b0]);
    sh.inv_l0 = P::Load(&a.inv_l0[b0]);
    sh.ea = P::Load(&a.ea[b0]);
    sh.k_t = P::Load(&a.k_t[b0]);
    sh.k_tw = P::Load(&a.k_tw[b0]);
    sh.k_be = P::Load(&a.k_be[b0]);
    sh.c_n = P::Load(&a.c_n[b0]);
    sh.c_t = P::Load(&a.c_t[b0]);
    BondHistoryT<P> h;
    h.shear = load3(a.shear_x, a.shear_y, a.shear_z);
    h.twist = P::Load(&a.twist[b0]);
    h.bend = load3(a.bend_x, a.bend_y, a.bend_z);
    h.axis = load3(a.axis_x, a.axis_y, a.axis_z);
    const P state_before = P::Load(&a.state[b0]);
    h.state = state_before;
    h.plastic = P::Load(&a.plastic[b0]);
    const BondLoadsT<P> l =
        BeamBondT<P>(s.bond_params_, sh, GatherPack<P>(s.x_, pi), GatherPack<P>(s.x_, pj),
                     GatherPack<P>(s.v_, pi), GatherPack<P>(s.v_, pj), GatherPack<P>(s.w_, pi),
                     GatherPack<P>(s.w_, pj), s.history_dt_, &h);
    h.shear.x.Store(&a.shear_x[b0]);
    h.shear.y.Store(&a.shear_y[b0]);
    h.shear.z.Store(&a.shear_z[b0]);
    h.twist.Store(&a.twist[b0]);
    h.bend.x.Store(&a.bend_x[b0]);
    h.bend.y.Store(&a.bend_y[b0]);
    h.bend.z.Store(&a.bend_z[b0]);
    h.axis.x.Store(&a.axis_x[b0]);
    h.axis.y.Store(&a.axis_y[b0]);
    h.axis.z.Store(&a.axis_z[b0]);
    h.state.Store(&a.state[b0]);
    h.plastic.Store(&a.plastic[b0]);
    l.normal_stress.Store(&s.bond_stress_[b0]);
    StoreHalves(s, b0, s.bond_slots_ + b0, l.force_i, l.moment_i, l.moment_j);
    return Not(h.state == state_before).Any();
  }

  template <class P>
  static bool BondBlock(CpuSystem& s, std::size_t block) {
    bool changed = false;
    for (std::size_t b0 = CpuSystem::kBondBlock * block; b0 < CpuSystem::kBondBlock * (block + 1);
         b0 += P::kWidth) {
      changed = BondPack<P>(s, b0) || changed;
    }
    return changed;
  }

  // Listed particle pairs k0 .. k0 + W − 1 (< pair_slots_), in list order: the law on every
  // lane, kept where the pair touches (a real pair, |d| < r_i + r_j); the halves and spring
  // of a lane that does not touch are stored as zero (history dropped on separation).
  template <class P>
  static void PairPack(CpuSystem& s, std::size_t k0, CpuSystem::OverlapTally* tally) {
    constexpr int W = P::kWidth;
    const std::uint32_t* pi = &s.pair_pi_[k0];
    const std::uint32_t* pj = &s.pair_pj_[k0];
    ContactKinematicsT<P> c;
    c.r_i = P::Load(&s.pair_ri_[k0]);
    c.r_j = P::Load(&s.pair_rj_[k0]);
    const V3Generic<P> d = GatherPack<P>(s.x_, pi) - GatherPack<P>(s.x_, pj);
    const P rs = c.r_i + c.r_j;
    P lane;
    for (int l = 0; l < W; ++l) lane.v[l] = static_cast<double>(k0 + l);
    const auto touch = And(SpheresTouchT<P>(d, rs), lane < static_cast<double>(s.pairs_.size()));
    SphereNormalOverlapT<P>(d, rs, &c.n, &c.overlap);
    const P ratio = c.overlap / Select(c.r_j < c.r_i, c.r_j, c.r_i);  // ξ/r_min, as std::min
    c.r_eff = P::Load(&s.pair_reff_[k0]);
    c.m_eff = P::Load(&s.pair_meff_[k0]);
    c.v_i = GatherPack<P>(s.v_, pi);
    c.w_i = GatherPack<P>(s.w_, pi);
    c.v_j = GatherPack<P>(s.v_, pj);
    c.w_j = GatherPack<P>(s.w_, pj);
    ContactParamsT<P> p;
    p.tangential_limit = s.rules_.tangential_limit;
    p.arm = s.rules_.contact_arm;
    const std::uint32_t* pp = &s.pair_param_[k0];
    bool one_type = true;
    for (int l = 1; l < W; ++l) one_type = one_type && pp[l] == pp[0];
    if (one_type) {  // the common case: broadcast one contact type
      const ContactParams& q = s.pp_params_[pp[0]];
      p.e_star = q.e_star;
      p.g_star = q.g_star;
      p.alpha = q.alpha;
      p.sqrt_kt_kn = q.sqrt_kt_kn;
      p.mu_s = q.mu_s;
      p.mu_r = q.mu_r;
    } else {
      for (int l = 0; l < W; ++l) SetLane(p, l, s.pp_params_[pp[l]]);
    }
    V3Generic<P> spring{P::Load(&s.pair_sx_[k0]), P::Load(&s.pair_sy_[k0]),
                        P::Load(&s.pair_sz_[k0])};
    const ContactLoadsT<P> out = HertzMindlinContactT<P>(p, c, s.history_dt_, &spring);
    const P zero(0.0);
    const V3Generic<P> none{zero, zero, zero};
    spring = Select(touch, spring, none);
    spring.x.Store(&s.pair_sx_[k0]);
    spring.y.Store(&s.pair_sy_[k0]);
    spring.z.Store(&s.pair_sz_[k0]);
    StoreHalves(s, s.contact_base_ + k0, s.contact_base_ + s.pair_slots_ + k0,
                Select(touch, out.force_i, none), Select(touch, out.moment_i, none),
                Select(touch, out.moment_j, none));
    // Flags and the large-overlap tally (max and count: order-independent), without a branch
    // per lane (which lanes touch varies from pack to pack).
    const auto over = And(touch, ratio > s.rules_.overlap_warning_ratio);
    const P ratio_on = Select(touch, ratio, zero);  // the tally's max starts at 0
    std::uint8_t* flags = &s.pair_active_[k0];
    std::uint64_t counted = 0;
    double max_ratio = tally->max_ratio;
    for (int l = 0; l < W; ++l) {
      const std::uint8_t on = LaneOn(touch, l) ? 0xFF : 0;
      const std::uint8_t ov = LaneOn(over, l) ? CpuSystem::kOverlapCounted : 0;
      const std::uint8_t old = flags[l];
      counted += (ov & ~old) / CpuSystem::kOverlapCounted;  // 1: newly over the warning ratio
      flags[l] = (old | CpuSystem::kActive | ov) & on;      // 0 where it does not touch
      max_ratio = std::max(max_ratio, ratio_on.v[l]);
    }
    tally->contacts += counted;
    tally->max_ratio = max_ratio;
  }

  template <class P>
  static void PairChunk(CpuSystem& s, std::size_t chunk, CpuSystem::OverlapTally* tally) {
    const std::size_t k1 = std::min((chunk + 1) * kChunk, s.pair_slots_);
    for (std::size_t k0 = chunk * kChunk; k0 < k1; k0 += P::kWidth) PairPack<P>(s, k0, tally);
  }

  // Particle–wall candidates kChunk chunk .. kChunk (chunk + 1) − 1, in two passes: a scalar
  // pass tests which touch (WallOverlap), clears the half and spring of those that do not and
  // copies what the law needs of each touching one (the wall normal and overlap, r_i, m_i,
  // velocities, spin, spring) into column arrays; the pack pass loads whole packs from the
  // columns, runs the law and writes each lane's half and spring. The tail pack is padded
  // with copies of its last touching pair, whose results are not written.
  template <class P>
  static void WallChunk(CpuSystem& s, std::size_t chunk, CpuSystem::OverlapTally* tally) {
    constexpr int W = P::kWidth;
    alignas(64) double col[kColumns][kStride];
    std::uint32_t idx[kStride];
    const ContactParams* prm[kStride];
    const std::size_t k0 = chunk * kChunk;
    const std::size_t k1 = std::min(k0 + kChunk, s.wall_pairs_.size());
    std::size_t nt = 0;
    for (std::size_t k = k0; k < k1; ++k) {
      const CpuSystem::WallPair& wp = s.wall_pairs_[k];
      const std::uint32_t i = wp.i;
      Vec3 nrm;
      const double xi = s.WallOverlap(wp.wall, i, &nrm);
      if (!(xi > 0.0)) {
        s.wall_spring_[k] = Vec3{};
        s.wall_counted_[k] = 0;
        s.half_[s.wall_base_ + k] = CpuSystem::HalfRow{};
        continue;
      }
      const CpuWall& wall = s.walls_[wp.wall];
      // WallKinematics: r_j = 0, r* = r_i, m* = m_i, the plane's velocity, no spin.
      const Vec3 vj = wall.kind == CpuWall::kPlane ? wall.velocity : Vec3{};
      const Vec3 sp = s.wall_spring_[k];
      prm[nt] = &s.pw_params_[wp.wall * s.n_materials_ + s.material_[i]];
      const Vec3 vi = s.v_[i], wi = s.w_[i];
      const double row[kColumns] = {nrm.x, nrm.y, nrm.z, xi,   s.radius_[i], s.mass_[i],
                                    vi.x,  vi.y,  vi.z,  wi.x, wi.y,         wi.z,
                                    vj.x,  vj.y,  vj.z,  sp.x, sp.y,         sp.z};
      for (int c = 0; c < kColumns; ++c) col[c][nt] = row[c];
      idx[nt++] = static_cast<std::uint32_t>(k);
    }
    if (nt == 0) return;
    const std::size_t packed = (nt + W - 1) / W * W;
    for (std::size_t t = nt; t < packed; ++t) {  // padding: copies of the last touching pair
      for (int c = 0; c < kColumns; ++c) col[c][t] = col[c][nt - 1];
      idx[t] = idx[nt - 1];
      prm[t] = prm[nt - 1];
    }
    const double warn = s.rules_.overlap_warning_ratio;
    for (std::size_t t0 = 0; t0 < packed; t0 += W) {
      auto ld = [&](int c) { return P::Load(&col[c][t0]); };
      auto ld3 = [&](int c) { return V3Generic<P>{ld(c), ld(c + 1), ld(c + 2)}; };
      ContactKinematicsT<P> c;
      c.n = ld3(kNx);
      c.overlap = ld(kXi);
      c.r_i = ld(kRi);
      c.r_j = 0.0;
      c.r_eff = c.r_i;
      c.m_eff = ld(kMi);
      const P ratio = c.overlap / c.r_i;
      c.v_i = ld3(kVix);
      c.w_i = ld3(kWix);
      c.v_j = ld3(kVjx);
      c.w_j = V3Generic<P>{P(0.0), P(0.0), P(0.0)};
      ContactParamsT<P> p;
      p.tangential_limit = s.rules_.tangential_limit;
      p.arm = s.rules_.contact_arm;
      for (int l = 0; l < W; ++l) SetLane(p, l, *prm[t0 + l]);
      V3Generic<P> spring = ld3(kSx);
      const ContactLoadsT<P> out = HertzMindlinContactT<P>(p, c, s.history_dt_, &spring);
      const int lanes = static_cast<int>(std::min<std::size_t>(W, nt - t0));
      for (int l = 0; l < lanes; ++l) {
        const std::size_t k = idx[t0 + l];
        tally->max_ratio = std::max(tally->max_ratio, ratio.v[l]);
        s.half_[s.wall_base_ + k] = {
            {out.force_i.x.v[l], out.force_i.y.v[l], out.force_i.z.v[l]},
            {out.moment_i.x.v[l], out.moment_i.y.v[l], out.moment_i.z.v[l]},
            {0.0, 0.0}};
        if (ratio.v[l] > warn && !s.wall_counted_[k]) {
          s.wall_counted_[k] = CpuSystem::kOverlapCounted;
          ++tally->contacts;
        }
        s.wall_spring_[k] = {spring.x.v[l], spring.y.v[l], spring.z.v[l]};
      }
    }
  }

  __attribute__((flatten)) static bool BondBaseline(CpuSystem& s, std::size_t b) {
    return BondBlock<D4>(s, b);
  }
  __attribute__((flatten, target("avx2"))) static bool BondAvx2(CpuSystem& s, std::size_t b) {
    return BondBlock<D4>(s, b);
  }
  __attribute__((flatten, target("avx512f,avx512dq,avx512vl"))) static bool BondAvx512(
      CpuSystem& s, std::size_t b) {
    return BondBlock<D8>(s, b);
  }
#define BPMCAL_CONTACT_KERNELS(name, attrs, pack)                                         \
  attrs static void Pair##name(CpuSystem& s, std::size_t c, CpuSystem::OverlapTally* t) { \
    PairChunk<pack>(s, c, t);                                                             \
  }                                                                                       \
  attrs static void Wall##name(CpuSystem& s, std::size_t c, CpuSystem::OverlapTally* t) { \
    WallChunk<pack>(s, c, t);                                                             \
  }
  __attribute__((flatten)) static void SumBaseline(CpuSystem& s, std::size_t q0, std::size_t q1) {
    SumRange<false>(s, q0, q1);
  }
  __attribute__((flatten, target("avx2"))) static void SumAvx2(CpuSystem& s, std::size_t q0,
                                                               std::size_t q1) {
    SumRange<false>(s, q0, q1);
  }
  __attribute__((flatten, target("avx512f,avx512dq,avx512vl"))) static void SumAvx512(
      CpuSystem& s, std::size_t q0, std::size_t q1) {
    SumRange<true>(s, q0, q1);
  }
  BPMCAL_CONTACT_KERNELS(Baseline, __attribute__((flatten)), D4)
  BPMCAL_CONTACT_KERNELS(Avx2, __attribute__((flatten, target("avx2"))), D4)
  BPMCAL_CONTACT_KERNELS(Avx512, __attribute__((flatten, target("avx512f,avx512dq,avx512vl"))), D8)
#undef BPMCAL_CONTACT_KERNELS
};

void CpuSystem::SelectKernels() {
  isa_ = ResolvedCpuKernelIsa();
  switch (isa_) {
    case CpuKernelIsa::kAvx512:
      bond_kernel_ = &CpuKernels::BondAvx512;
      pair_kernel_ = &CpuKernels::PairAvx512;
      wall_kernel_ = &CpuKernels::WallAvx512;
      sum_kernel_ = &CpuKernels::SumAvx512;
      break;
    case CpuKernelIsa::kAvx2:
      bond_kernel_ = &CpuKernels::BondAvx2;
      pair_kernel_ = &CpuKernels::PairAvx2;
      wall_kernel_ = &CpuKernels::WallAvx2;
      sum_kernel_ = &CpuKernels::SumAvx2;
      break;
    default:
      isa_ = CpuKernelIsa::kBaseline;
      bond_kernel_ = &CpuKernels::BondBaseline;
      pair_kernel_ = &CpuKernels::PairBaseline;
      wall_kernel_ = &CpuKernels::WallBaseline;
      sum_kernel_ = &CpuKernels::SumBaseline;
      break;
  }
}

}  // namespace bpmcal
