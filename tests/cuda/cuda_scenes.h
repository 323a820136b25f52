// Scenes of the CUDA tests and benchmark: the coarse bead of tests/physics/compaction_test.cc
// and the paper's bead (bench/solver), prepared (agglomerate expanded) and placed between a
// fixed bottom plate and a piston moving down at v_p, as scenario/run.cc sets up a compaction.
// Header-only so that bench/cuda can use it too.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "bpmcal/v1/scene.pb.h"
#include "common/formats/system_resolve.h"
#include "common/formats/validate.h"
#include "solver/backend/cuda/batch.h"
#include "solver/model/system_spec.h"
#include "solver/scenario/run.h"
#include "tests/physics/physics_testing.h"

namespace bpmcal::cuda_testing {

// True when `a` and `b` have the same length and the same bytes (bit equality, so that −0 ≠ +0
// and NaN payloads count).
template <class T>
bool SameBits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(T) * a.size()) == 0;
}

// Prints "device: NAME, N SMs, X GiB" for CUDA device 0 on stdout and returns true; without a
// usable device prints the reason on stderr and returns false (the benchmarks then exit 2).
inline bool PrintDevice0() {
  auto info = cuda::QueryDevice(0);
  if (!info.ok()) {
    std::fprintf(stderr, "%s\n", std::string(info.status().message()).c_str());
    return false;
  }
  std::printf("device: %s, %d SMs, %.1f GiB\n", info->name.c_str(), info->multiprocessors,
              info->total_bytes / 1073741824.0);
  return true;
}

// The coarse bead (56 particles, r = 328 µm; compaction_test.cc's structure), seed `seed`.
inline v1::Scene CoarseBead(std::uint64_t seed) {
  v1::Scene scene;
  physics_testing::AddMaterial(&scene, "aerogel", 5e6, 0.2, 90.0);
  physics_testing::AddMaterial(&scene, "steel", 210e9, 0.3, 7800.0);
  physics_testing::SetContactLaw(scene.mutable_particle_contact(), 0.5, 0.4, 0.2);
  physics_testing::SetContactLaw(scene.mutable_wall_contact(), 0.5, 0.4, 0.2);
  physics_testing::SetTable2BondLaw(scene.mutable_bond_law());
  v1::AgglomerateSpec* agg = scene.mutable_agglomerate();
  agg->set_diameter_m(3.28e-3);
  agg->set_particle_radius_m(328e-6);
  agg->set_solid_fraction(0.45);
  agg->set_seed(seed);
  agg->set_bond_radius_m(0.803 * 328e-6);
  agg->set_bond_gap_max_m(50e-6 * 328.0 / 152.5);
  return scene;
}

// The paper's bead (D 3.28 mm, r 152.5 µm, φ 0.555: ~690 particles, ~2,650 bonds; Table 2).
inline v1::Scene PaperBead(std::uint64_t seed) {
  v1::Scene scene;
  physics_testing::AddMaterial(&scene, "alginate aerogel", 5e6, 0.2, 90.0);
  physics_testing::AddMaterial(&scene, "steel", 2.1e11, 0.3, 7850.0);
  physics_testing::SetContactLaw(scene.mutable_particle_contact(), 0.5, 0.4, 0.2);
  physics_testing::SetContactLaw(scene.mutable_wall_contact(), 0.5, 0.4, 0.2);
  physics_testing::SetTable2BondLaw(scene.mutable_bond_law());
  scene.set_bonded_contact(v1::BONDED_CONTACT_AFTER_YIELD);
  v1::AgglomerateSpec* a = scene.mutable_agglomerate();
  a->set_diameter_m(3.28e-3);
  a->set_particle_radius_m(152.5e-6);
  a->set_solid_fraction(0.555);
  a->set_seed(seed);
  return scene;
}

// A prepared bead between plates: bottom at the lowest particle bottom (normal +z), piston
// `gap` above the top (normal −z) moving at −v_p ẑ; skin 0.1 r_min; domain the bead's box
// grown by 10 bead sizes; `spec` is ResolveScene of that scene plus the run part (Δt, skin,
// domain), for either backend.
struct Compaction {
  v1::Scene scene;
  SystemSpec spec;
  int piston = -1, bottom = -1;
};

inline absl::StatusOr<Compaction> MakeCompaction(const v1::Scene& bead, double v_p, double gap,
                                                 double dt) {
  absl::StatusOr<v1::Scene> prepared = PrepareScene(bead, nullptr);
  if (!prepared.ok()) return prepared.status();
  Compaction c;
  c.scene = *std::move(prepared);
  double lo = INFINITY, hi = -INFINITY, r_min = INFINITY;
  Vec3 bmin{INFINITY, INFINITY, INFINITY}, bmax{-INFINITY, -INFINITY, -INFINITY};
  for (const v1::Particle& p : c.scene.particles()) {
    const v1::Vec3& x = p.position_m();
    lo = std::min(lo, x.z() - p.radius_m());
    hi = std::max(hi, x.z() + p.radius_m());
    r_min = std::min(r_min, p.radius_m());
    bmin = {std::min(bmin.x, x.x()), std::min(bmin.y, x.y()), std::min(bmin.z, x.z())};
    bmax = {std::max(bmax.x, x.x()), std::max(bmax.y, x.y()), std::max(bmax.z, x.z())};
  }
  physics_testing::AddPlane(&c.scene, "bottom", {0, 0, lo}, {0, 0, 1}, 1);
  physics_testing::AddPlane(&c.scene, "piston", {0, 0, hi + gap}, {0, 0, -1}, 1);
  c.scene.mutable_walls(1)->mutable_velocity_m_s()->set_z(-v_p);
  c.bottom = 0;
  c.piston = 1;
  if (dt <= 0.0) dt = RecommendedTimeStep(c.scene);
  const double size = 10.0 * (hi - lo);
  absl::StatusOr<SystemSpec> spec = ResolveScene(c.scene);
  if (!spec.ok()) return spec.status();
  c.spec = *std::move(spec);
  c.spec.time_step_s = dt;
  c.spec.skin_m = 0.1 * r_min;
  c.spec.domain_min = bmin - Vec3{size, size, size};
  c.spec.domain_max = bmax + Vec3{size, size, size};
  return c;
}

}  // namespace bpmcal::cuda_testing
