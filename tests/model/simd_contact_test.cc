// The CPU backend runs the contact law on 4- and 8-wide packs (solver/backend/cpu/simd.h) of
// touching pairs. Each lane must give exactly the bits of the scalar law (same IEEE
// operations, no FMA): compared bit for bit over random contacts that mix every per-contact
// branch (zero and non-zero springs, springs along n, sticking and sliding, the dashpot alone
// above the Coulomb cap, zero spins, walls with r_j = 0), different contact constants per
// lane, and every rule combination.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "solver/backend/cpu/simd.h"
#include "solver/model/contact.h"

namespace bpmcal {
namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

struct Case {
  ContactParams p;
  ContactKinematics c;
  Vec3 spring;
};

Case RandomCase(std::mt19937& rng, TangentialLimitRule limit, ContactArmRule arm) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> pick(0, 5);
  Case k;
  const double e = 5e6 * (1.5 + u(rng)), restitution = 0.3 + 0.3 * (1.0 + u(rng));
  k.p = MakeContactParams(e, 0.2, 2e7, 0.3, restitution, 0.4 + 0.2 * u(rng),
                          pick(rng) == 0 ? 0.0 : 0.2, limit, arm);
  const double r = 1e-4 * (1.0 + 0.1 * u(rng));
  const Vec3 n0{u(rng), u(rng), u(rng)};
  k.c.n = (1.0 / Norm(n0)) * n0;
  k.c.overlap = 1e-6 * (1.0 + u(rng)) + 1e-9;
  k.c.r_i = r;
  k.c.r_j = pick(rng) == 0 ? 0.0 : 1e-4;  // a wall now and then
  k.c.r_eff = k.c.r_j > 0.0 ? r * k.c.r_j / (r + k.c.r_j) : r;
  k.c.m_eff = 4e-10 * (1.0 + 0.5 * u(rng));
  const double speed = pick(rng) < 2 ? 1e-4 : 0.1;  // slow: sticking; fast: sliding
  k.c.v_i = {speed * u(rng), speed * u(rng), speed * u(rng)};
  k.c.v_j = {speed * u(rng), speed * u(rng), speed * u(rng)};
  if (pick(rng) != 0) k.c.w_i = {100.0 * u(rng), 100.0 * u(rng), 100.0 * u(rng)};
  if (pick(rng) != 0 && k.c.r_j > 0.0) k.c.w_j = {100.0 * u(rng), 100.0 * u(rng), 100.0 * u(rng)};
  switch (pick(rng)) {
    case 0:
      break;  // zero spring
    case 1:
      k.spring = 1e-7 * k.c.n;  // along n: no direction left in the plane
      break;
    default:
      k.spring = {1e-7 * u(rng), 1e-7 * u(rng), 1e-7 * u(rng)};
  }
  return k;
}

// The pack law on W cases; out[l] = {force_i, moment_i, moment_j, spring, normal_elastic}.
template <class P>
void PackLaw(const Case* k, TangentialLimitRule limit, ContactArmRule arm, double (*out)[13]) {
  constexpr int W = P::kWidth;
  ContactParamsT<P> p;
  p.tangential_limit = limit;
  p.arm = arm;
  ContactKinematicsT<P> c;
  V3Generic<P> spring;
  for (int l = 0; l < W; ++l) {
    p.e_star.v[l] = k[l].p.e_star, p.g_star.v[l] = k[l].p.g_star;
    p.alpha.v[l] = k[l].p.alpha, p.sqrt_kt_kn.v[l] = k[l].p.sqrt_kt_kn;
    p.mu_s.v[l] = k[l].p.mu_s, p.mu_r.v[l] = k[l].p.mu_r;
    const ContactKinematics& s = k[l].c;
    auto put = [&](V3Generic<P>* d, Vec3 v) { d->x.v[l] = v.x, d->y.v[l] = v.y, d->z.v[l] = v.z; };
    put(&c.n, s.n), put(&c.v_i, s.v_i), put(&c.w_i, s.w_i), put(&c.v_j, s.v_j);
    put(&c.w_j, s.w_j), put(&spring, k[l].spring);
    c.overlap.v[l] = s.overlap, c.r_i.v[l] = s.r_i, c.r_j.v[l] = s.r_j;
    c.r_eff.v[l] = s.r_eff, c.m_eff.v[l] = s.m_eff;
  }
  const ContactLoadsT<P> o = HertzMindlinContactT<P>(p, c, 5e-8, &spring);
  for (int l = 0; l < W; ++l) {
    const double v[13] = {o.force_i.x.v[l],     o.force_i.y.v[l],  o.force_i.z.v[l],
                          o.moment_i.x.v[l],    o.moment_i.y.v[l], o.moment_i.z.v[l],
                          o.moment_j.x.v[l],    o.moment_j.y.v[l], o.moment_j.z.v[l],
                          spring.x.v[l],        spring.y.v[l],     spring.z.v[l],
                          o.normal_elastic.v[l]};
    for (int q = 0; q < 13; ++q) out[l][q] = v[q];
  }
}
// The 8-wide masks are AVX-512 instructions (simd.h): built for AVX-512, run only where the
// CPU has it.
__attribute__((target("avx512f,avx512dq,avx512vl"), flatten)) void PackLaw8(
    const Case* k, TangentialLimitRule limit, ContactArmRule arm, double (*out)[13]) {
  PackLaw<D8>(k, limit, arm, out);
}
void PackLaw4(const Case* k, TangentialLimitRule limit, ContactArmRule arm, double (*out)[13]) {
  PackLaw<D4>(k, limit, arm, out);
}

template <int W>
void ExpectLanesMatch(TangentialLimitRule limit, ContactArmRule arm,
                      void (*pack_law)(const Case*, TangentialLimitRule, ContactArmRule,
                                       double (*)[13])) {
  std::mt19937 rng(11 + W + 3 * static_cast<int>(limit) + 7 * static_cast<int>(arm));
  int sliding = 0;
  for (int round = 0; round < 400; ++round) {
    Case k[W];
    for (int l = 0; l < W; ++l) k[l] = RandomCase(rng, limit, arm);
    double got[W][13];
    pack_law(k, limit, arm, got);
    for (int l = 0; l < W; ++l) {
      Vec3 ref_spring = k[l].spring;
      const ContactLoads ref = HertzMindlinContact(k[l].p, k[l].c, 5e-8, &ref_spring);
      const double fn = Dot(ref.force_i, k[l].c.n);
      const Vec3 ft = ref.force_i - fn * k[l].c.n;
      sliding += Norm2(ft) >= 0.999 * k[l].p.mu_s * k[l].p.mu_s * fn * fn;
      const double want[] = {ref.force_i.x,     ref.force_i.y,  ref.force_i.z,  ref.moment_i.x,
                             ref.moment_i.y,    ref.moment_i.z, ref.moment_j.x, ref.moment_j.y,
                             ref.moment_j.z,    ref_spring.x,   ref_spring.y,   ref_spring.z,
                             ref.normal_elastic};
      for (int q = 0; q < 13; ++q) {
        ASSERT_TRUE(SameBits(got[l][q], want[q])) << "round " << round << " lane " << l << " value "
                                                  << q << ": " << got[l][q] << " vs " << want[q];
      }
    }
  }
  // Both regimes were exercised (a large share of the fast contacts slides).
  EXPECT_GT(sliding, 40 * W);  // of 400 W contacts
  EXPECT_LT(sliding, 380 * W);
}

TEST(SimdContact, FourLanesMatchTheScalarLawBitForBit) {
  for (auto limit : {TangentialLimitRule::kTotal, TangentialLimitRule::kSpringOnly}) {
    for (auto arm : {ContactArmRule::kReduced, ContactArmRule::kRadius}) {
      ExpectLanesMatch<4>(limit, arm, &PackLaw4);
    }
  }
}

TEST(SimdContact, EightLanesMatchTheScalarLawBitForBit) {
  if (!__builtin_cpu_supports("avx512f") || !__builtin_cpu_supports("avx512dq") ||
      !__builtin_cpu_supports("avx512vl")) {
    GTEST_SKIP() << "no AVX-512 on this CPU";
  }
  for (auto limit : {TangentialLimitRule::kTotal, TangentialLimitRule::kSpringOnly}) {
    for (auto arm : {ContactArmRule::kReduced, ContactArmRule::kRadius}) {
      ExpectLanesMatch<8>(limit, arm, &PackLaw8);
    }
  }
}

}  // namespace
}  // namespace bpmcal
