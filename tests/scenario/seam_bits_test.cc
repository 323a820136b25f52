// Pins the bits of whole runs across the backend-seam refactor (issue 11 §1). The values were
// computed on main before RunSimulation drove the Backend interface (commit 8f0f2fd) and held
// unchanged through the refactor (commit "seam: the CPU backend implements Backend"). Two
// output changes of issue 8 §2.6 then re-pinned some of them on purpose: state samples and
// snapshots write velocities synchronised with the positions (v + (F/m + g) Δt/2 instead of
// the integrator's half-step v), and an explicit scene has no solid fraction. The coarse
// bead's result hash (curve, bond statistics, facts) is still main's: the dynamics did not
// change. A refactor that changes any bit of any output fails here. What is hashed: every curve
// point, bond-statistics sample, state sample, histogram edge and structure statistic, the facts
// that do not depend on the machine (steps, Δt, model time, stop reason, first contact, recommended
// Δt, rebuilds, overlaps), and every VTK snapshot's arrays. Excluded: wall time, steps/s, code
// version, device and thread count (machine facts). The hash is FNV-1a 64 over the
// deterministic protobuf serialisation, which is stable for messages without maps.
//
// If a change is MEANT to alter results (a physics fix), recompute the constants with
// `scenario_seam_bits_test` (it prints them) and say why in the
// commit.
#include <cstdint>
#include <cstdio>
#include <string>

#include "common/formats/spec_file.h"
#include "google/protobuf/io/coded_stream.h"
#include "google/protobuf/io/zero_copy_stream_impl_lite.h"
#include "gtest/gtest.h"
#include "solver/scenario/run.h"

namespace bpmcal {
namespace {

struct Fnv {
  std::uint64_t h = 1469598103934665603ull;
  void Add(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t k = 0; k < n; ++k) h = (h ^ b[k]) * 1099511628211ull;
  }
  void Add(const google::protobuf::Message& m) {
    std::string s;
    google::protobuf::io::StringOutputStream out(&s);
    google::protobuf::io::CodedOutputStream coded(&out);
    coded.SetSerializationDeterministic(true);
    m.SerializeToCodedStream(&coded);
    coded.Trim();
    Add(s.data(), s.size());
  }
};

struct Hashes {
  std::uint64_t result = 0, snapshots = 0;
  int snapshot_count = 0;
};

Hashes RunAndHash(const std::string& spec_file, void (*edit)(v1::SimulationSpec*)) {
  absl::StatusOr<v1::SimulationSpec> spec =
      LoadSpecFile(std::string(BPMCAL_SOURCE_DIR) + "/examples/" + spec_file);
  EXPECT_TRUE(spec.ok()) << spec.status();
  if (!spec.ok()) return {};
  edit(&*spec);
  Fnv snaps;
  int count = 0;
  RunOptions opt;
  opt.threads = 1;
  opt.on_snapshot = [&](const Snapshot& s) {
    ++count;
    snaps.Add(&s.step, sizeof s.step);
    snaps.Add(&s.time_s, sizeof s.time_s);
    snaps.Add(s.position_xyz, 3 * s.particle_count * sizeof(double));
    snaps.Add(s.velocity_xyz, 3 * s.particle_count * sizeof(double));
    snaps.Add(s.force_xyz, 3 * s.particle_count * sizeof(double));
    snaps.Add(s.radius, s.particle_count * sizeof(double));
    snaps.Add(s.agglomerate, s.particle_count * sizeof(std::uint32_t));
    snaps.Add(s.bond_ij, 2 * s.bond_count * sizeof(std::uint32_t));
    snaps.Add(s.bond_state, s.bond_count);
    snaps.Add(s.bond_normal_stress_pa, s.bond_count * sizeof(double));
    for (const SnapshotWall& w : s.walls) {
      snaps.Add(&w.cylinder, 1);
      snaps.Add(w.point_m, sizeof w.point_m);
      snaps.Add(w.normal, sizeof w.normal);
      snaps.Add(&w.radius_m, sizeof w.radius_m);
    }
    snaps.Add(&s.final, 1);
  };
  absl::StatusOr<v1::SimulationResult> r = RunSimulation(*spec, opt);
  EXPECT_TRUE(r.ok()) << r.status();
  if (!r.ok()) return {};
  v1::RunFacts* f = r->mutable_facts();
  f->clear_wall_time_s();
  f->clear_steps_per_s();
  f->clear_code_version();
  f->clear_device();
  f->clear_threads();
  Fnv res;
  res.Add(*r);
  return {res.h, snaps.h, count};
}

// The coarse-aerogel example (82 particles, agglomerate seed 1) compacted to 2 N: plates,
// first contact, bond yields, VTK every 0.5 ms, bond statistics every 0.1 ms.
void CoarseToTwoNewtons(v1::SimulationSpec* spec) {
  spec->mutable_scenario()->mutable_stop()->set_max_force_n(2.0);
  spec->mutable_scenario()->mutable_outputs()->set_vtk_interval_s(5e-4);
  spec->mutable_scenario()->mutable_outputs()->set_bond_stats_interval_s(1e-4);
}

// The bonded-pair example (a dynamic run with state samples and a wall), to 2e-4 s.
void BondedPair(v1::SimulationSpec* spec) {
  spec->mutable_scenario()->mutable_outputs()->set_vtk_interval_s(5e-5);
}

void Print(const char* name, const Hashes& h) {
  std::printf("%s: result 0x%016llxull, snapshots 0x%016llxull, %d snapshots\n", name,
              static_cast<unsigned long long>(h.result),
              static_cast<unsigned long long>(h.snapshots), h.snapshot_count);
}

TEST(SeamBitsTest, CoarseBeadCompactionIsBitIdenticalToMain) {
  const Hashes h = RunAndHash("coarse-aerogel/spec.json", CoarseToTwoNewtons);
  Print("coarse", h);
  EXPECT_EQ(h.result, 0x7f2d411119bfecbfull);
  EXPECT_EQ(h.snapshots, 0xce812d465d6ea6f3ull);
  EXPECT_EQ(h.snapshot_count, 32);
}

TEST(SeamBitsTest, BondedPairDynamicRunIsBitIdenticalToMain) {
  const Hashes h = RunAndHash("bonded-pair/spec.json", BondedPair);
  Print("pair", h);
  EXPECT_EQ(h.result, 0x74f948e7fd0152ccull);
  EXPECT_EQ(h.snapshots, 0x38d2c343c4bdbe65ull);
  EXPECT_EQ(h.snapshot_count, 5);
}

}  // namespace
}  // namespace bpmcal
