// CUDA batch benchmark (issue 11 §4): µs per batch step and particle-steps/s for the paper bead
// (690 particles, ~2,650 bonds, Table 2, piston at 3 mm/s touching the top, Δt = 5e-8 s) alone
// and in batches of 132, 528 and 1,056 beads (seeds 1..4 repeated), one thread block per bead.
//
// Usage: bpmcal_bench_cuda [steps per measurement (default 2000)] [batch sizes... (default
// 1 132 528 1056)]. Each measurement: 200 warm-up steps, then `steps` steps in launches of
// 1,000 (the host reads the member states back after each), timed by the host clock around the
// launches (every launch ends in a stream synchronisation). Prints one table line per batch and
// the state of the members (all must still be running).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "solver/backend/cuda/batch.h"
#include "tests/cuda/cuda_scenes.h"

using bpmcal::cuda::BatchOptions;
using bpmcal::cuda::CudaBatch;
using bpmcal::cuda::MemberRequest;

namespace {

double RunSteps(CudaBatch& batch, std::uint64_t steps) {
  const auto t0 = std::chrono::steady_clock::now();
  for (std::uint64_t done = 0; done < steps;) {
    const std::uint64_t k = std::min<std::uint64_t>(1000, steps - done);
    std::vector<MemberRequest> reqs(batch.size(), MemberRequest{k, {}});
    if (auto st = batch.Run(reqs); !st.ok()) {
      std::fprintf(stderr, "%s\n", std::string(st.message()).c_str());
      std::exit(1);
    }
    done += k;
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  const std::uint64_t steps = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 2000;
  std::vector<std::size_t> sizes;
  for (int k = 2; k < argc; ++k) sizes.push_back(std::strtoull(argv[k], nullptr, 10));
  if (sizes.empty()) sizes = {1, 132, 528, 1056};
  if (!bpmcal::cuda_testing::PrintDevice0()) return 2;
  std::vector<bpmcal::SystemSpec> beads;
  std::size_t particles_total = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    auto c = bpmcal::cuda_testing::MakeCompaction(bpmcal::cuda_testing::PaperBead(seed), 3e-3,
                                                  1e-12, 5e-8);
    if (!c.ok()) {
      std::fprintf(stderr, "%s\n", std::string(c.status().message()).c_str());
      return 1;
    }
    std::printf("bead seed %llu: %zu particles, %zu bonds\n", static_cast<unsigned long long>(seed),
                c->spec.particle_count(), c->spec.bond_count());
    particles_total += c->spec.particle_count();
    beads.push_back(std::move(c->spec));
  }
  std::printf("%8s %6s %3s %10s %12s %14s %16s %10s\n", "members", "shared", "bps", "steps",
              "wall_s", "us_per_step", "particle_steps/s", "MB_device");
  for (std::size_t size : sizes) {
    for (int variant = 0; variant < 3; ++variant) {
      // 0: shared memory, 1 block/SM registers; 1: the same with 2 blocks/SM; 2: global memory.
      const bool shared = variant != 2;
      if (variant == 2 && size != 1 && size != 132) continue;
      std::vector<const bpmcal::SystemSpec*> members;
      std::size_t particles = 0;
      for (std::size_t k = 0; k < size; ++k) {
        members.push_back(&beads[k % beads.size()]);
        particles += members.back()->particle_count();
      }
      BatchOptions o;
      o.shared_memory = shared;
      o.blocks_per_sm = variant == 1 ? 2 : 1;
      auto batch = CudaBatch::Create(members, o);
      if (!batch.ok()) {
        std::printf("%8zu %6d refused: %s\n", size, shared,
                    std::string(batch.status().message()).c_str());
        continue;
      }
      RunSteps(**batch, 200);
      const double secs = RunSteps(**batch, steps);
      std::size_t running = 0;
      for (std::size_t m = 0; m < size; ++m) {
        if ((*batch)->state(m).status == bpmcal::cuda::kMemberRunning) ++running;
      }
      std::printf("%8zu %6d %3d %10llu %12.4f %14.3f %16.4g %10.1f%s\n", size, shared,
                  o.blocks_per_sm, static_cast<unsigned long long>(steps), secs, 1e6 * secs / steps,
                  particles * steps / secs, (*batch)->device_bytes() / 1e6,
                  running == size ? "" : "  (some members stopped!)");
    }
  }
  (void)particles_total;
  return 0;
}
