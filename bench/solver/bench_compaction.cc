// Whole-compaction benchmark (issue 8): the paper's bead (examples/single-aerogel/spec.json,
// ~690 particles, ~2650 bonds, Table 2 laws) compacted at 0.3 m/s to 2.82 mm (188,000 steps of
// 5e-8 s), one thread, through the public RunSimulation, VTK off. Prints the whole run's
// wall and CPU µs/step and, per tenth of the run, the CPU µs/step and the piston force, so
// the growth of the step cost as the bead flattens is visible, and a census of the pairs the
// contact loop works on at ten instants (contacts, contacts between bonded neighbours, pairs
// within the Verlet skin; taken from snapshots, outside the timed arithmetic but inside the
// run: it adds ~1 % of CPU time to the tenth it falls in).
//
// Usage: bpmcal_bench_compaction [SPEC.json (default examples/single-aerogel/spec.json)]
//                                [piston m/s (default 0.3)] [displacement m (default 2.82e-3)]
// Profile with: perf record -e cpu-clock -g bpmcal_bench_compaction (docs/performance.md).
// It also prints an FNV-1a hash of every snapshot's positions, velocities, forces and bond
// states: a kernel change that is meant to keep the bits must keep this hash.
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "common/formats/spec_file.h"
#include "solver/backend/cpu/system.h"
#include "solver/scenario/run.h"

namespace {

double ProcessCpuSeconds() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

// Pair census of one snapshot (O(n^2), ten times a run): what the contact loop works on.
struct Census {
  double time_s = 0;
  int contacts = 0;         // overlapping particle pairs
  int bonded_contacts = 0;  // ... whose bond still exists (quasi-broken: contact allowed)
  int near = 0;             // pairs within the Verlet skin (gap <= 0.1 r) not blocked by an
                            // intact bond: about the pair list's length
  int intact_bonds = 0;
};

Census Count(const bpmcal::Snapshot& s) {
  Census c;
  c.time_s = s.time_s;
  std::set<std::pair<std::uint32_t, std::uint32_t>> intact, bonded;
  for (std::size_t b = 0; b < s.bond_count; ++b) {
    const auto key = std::minmax(s.bond_ij[2 * b], s.bond_ij[2 * b + 1]);
    bonded.insert(key);
    if (s.bond_state[b] == 0) intact.insert(key), ++c.intact_bonds;
  }
  for (std::uint32_t i = 0; i < s.particle_count; ++i) {
    for (std::uint32_t j = i + 1; j < s.particle_count; ++j) {
      double d2 = 0;
      for (int k = 0; k < 3; ++k) {
        const double d = s.position_xyz[3 * i + k] - s.position_xyz[3 * j + k];
        d2 += d * d;
      }
      const double gap = std::sqrt(d2) - s.radius[i] - s.radius[j];
      const bool blocked = intact.count({i, j}) > 0;
      if (gap < 0 && !blocked) {
        ++c.contacts;
        if (bonded.count({i, j})) ++c.bonded_contacts;
      }
      if (gap <= 0.1 * std::min(s.radius[i], s.radius[j]) && !blocked) ++c.near;
    }
  }
  return c;
}

// FNV-1a 64 over raw bytes (the bit check of a kernel change).
struct Fnv {
  std::uint64_t h = 1469598103934665603ull;
  void Add(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t k = 0; k < n; ++k) h = (h ^ b[k]) * 1099511628211ull;
  }
};

struct Mark {
  std::uint64_t steps;
  double cpu_s, displacement_m, force_n;
};

}  // namespace

int main(int argc, char** argv) {
  const std::string path =
      argc > 1 ? argv[1] : std::string(BPMCAL_SOURCE_DIR) + "/examples/single-aerogel/spec.json";
  const double velocity = argc > 2 ? std::atof(argv[2]) : 0.3;
  const double displacement = argc > 3 ? std::atof(argv[3]) : 2.82e-3;
  absl::StatusOr<bpmcal::v1::SimulationSpec> spec = bpmcal::LoadSpecFile(path);
  if (!spec.ok()) {
    std::fprintf(stderr, "%s\n", spec.status().ToString().c_str());
    return 1;
  }
  bpmcal::v1::Scenario* sc = spec->mutable_scenario();
  sc->mutable_compaction()->set_piston_velocity_m_s(velocity);
  sc->mutable_stop()->set_max_displacement_m(displacement);
  sc->mutable_stop()->set_max_force_n(1e9);  // the displacement ends it
  // Snapshots only for the census, ten per run (the time to the displacement, plus the gap).
  sc->mutable_outputs()->set_vtk_interval_s((displacement + sc->compaction().initial_gap_m()) /
                                            velocity / 10.0);
  sc->mutable_outputs()->set_progress_interval_steps(1000);

  // BPMCAL_CPU_KERNELS=baseline|avx2|avx512 forces the CPU kernels (default: the widest).
  if (const char* k = std::getenv("BPMCAL_CPU_KERNELS")) {
    const std::string want = k;
    bpmcal::SetCpuKernelIsa(want == "baseline" ? bpmcal::CpuKernelIsa::kBaseline
                            : want == "avx2"   ? bpmcal::CpuKernelIsa::kAvx2
                                               : bpmcal::CpuKernelIsa::kAvx512);
  }
  bpmcal::RunOptions opt;
  opt.threads = 1;
  opt.exact_threads = true;
  std::vector<Mark> marks;
  opt.on_progress = [&](const bpmcal::RunProgress& p) {
    marks.push_back({p.steps, ProcessCpuSeconds(), p.displacement_m, p.piston_force_n});
  };
  std::vector<Census> census;
  Fnv state_hash;
  opt.on_snapshot = [&](const bpmcal::Snapshot& s) {
    census.push_back(Count(s));
    state_hash.Add(s.position_xyz, 3 * s.particle_count * sizeof(double));
    state_hash.Add(s.velocity_xyz, 3 * s.particle_count * sizeof(double));
    state_hash.Add(s.force_xyz, 3 * s.particle_count * sizeof(double));
    state_hash.Add(s.bond_state, s.bond_count);
  };
  absl::StatusOr<bpmcal::v1::SimulationResult> r = bpmcal::RunSimulation(*spec, opt);
  if (!r.ok()) {
    std::fprintf(stderr, "run failed: %s\n", r.status().ToString().c_str());
    return 1;
  }
  const auto& f = r->facts();
  std::printf("# %s at %g m/s to %g m, 1 thread\n", path.c_str(), velocity, displacement);
  std::printf("# device: %s\n", f.device().c_str());
  std::printf("# particles %u, bonds %u, steps %llu, neighbour rebuilds %u, wall %.2f s\n",
              r->structure().particles(), r->structure().bonds(),
              static_cast<unsigned long long>(f.steps()), f.neighbor_rebuilds(), f.wall_time_s());
  const double cpu = marks.size() > 1 ? marks.back().cpu_s - marks.front().cpu_s : 0.0;
  const double steps =
      marks.size() > 1 ? static_cast<double>(marks.back().steps - marks.front().steps) : 0.0;
  std::printf("# whole run: %.1f µs/step (wall), %.1f CPU µs/step\n", 1e6 / f.steps_per_s(),
              steps > 0 ? 1e6 * cpu / steps : 0.0);
  std::printf("# state hash 0x%016llx (%zu snapshots)\n",
              static_cast<unsigned long long>(state_hash.h), census.size());
  std::printf("| tenth | steps | displacement (mm) | piston force (N) | CPU µs/step |\n");
  std::printf("|---:|---:|---:|---:|---:|\n");
  for (int t = 0; t < 10 && marks.size() > 10; ++t) {
    const Mark& a = marks[t * (marks.size() - 1) / 10];
    const Mark& b = marks[(t + 1) * (marks.size() - 1) / 10];
    std::printf("| %d | %llu–%llu | %.3f | %.3g | %.1f |\n", t + 1,
                static_cast<unsigned long long>(a.steps), static_cast<unsigned long long>(b.steps),
                1e3 * b.displacement_m, b.force_n,
                1e6 * (b.cpu_s - a.cpu_s) / static_cast<double>(b.steps - a.steps));
  }
  std::printf(
      "\n| model time (ms) | contacts | of which bonded | pairs within skin | intact bonds |\n");
  std::printf("|---:|---:|---:|---:|---:|\n");
  for (const Census& c : census) {
    std::printf("| %.3f | %d | %d | %d | %d |\n", 1e3 * c.time_s, c.contacts, c.bonded_contacts,
                c.near, c.intact_bonds);
  }
  return 0;
}
