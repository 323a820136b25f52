#include "solver/structure/packing.h"

#include <algorithm>
#include <cmath>

#include "solver/structure/cell_grid.h"
#include "solver/structure/random.h"

namespace bpmcal {
namespace {

// Each sphere of an overlapping pair moves by kPushFactor x (overlap / 2) per sweep. With 1 an
// isolated pair ends exactly touching and crowded clusters approach zero overlap only
// geometrically; with 2 an isolated pair ends with a gap equal to its old overlap, which lets
// a cluster relax in few sweeps (pushes are one-sided, so over-pushing opens gaps instead of
// oscillating). Measured for the paper's bead (690 spheres, phi 0.555, tolerance 0.1 um, seeds
// 1-3): sweeps 1341-1696 (factor 1.0), 1044-1242 (1.1), 453-694 (1.5), 131-186 (1.8), 66-71
// (2.0); at phi 0.58 factor 1.5 needs 3000-8600 sweeps, 2.0 needs 140-160. Bond counts differ
// by ~2 % between factors (2624-2733), comparable to the seed-to-seed spread.
constexpr double kPushFactor = 2.0;

Vec3 RandomPointInBall(Xoshiro256& rng, double radius) {
  // Rejection sampling from the enclosing cube: uniform in the ball, portable bit for bit.
  for (;;) {
    const Vec3 p{rng.Uniform(-1.0, 1.0), rng.Uniform(-1.0, 1.0), rng.Uniform(-1.0, 1.0)};
    if (Norm2(p) <= 1.0) return radius * p;
  }
}

}  // namespace

PackingResult PackSpheresInSphere(const PackingParams& params) {
  PackingResult result;
  const double r = params.particle_radius_m;
  const double inner = params.envelope_radius_m - r;  // centres stay within this ball
  const double contact = 2.0 * r;
  Xoshiro256 rng(params.seed);
  std::vector<Vec3>& x = result.positions_m;
  x.resize(params.count);
  for (Vec3& p : x) p = RandomPointInBall(rng, inner);  // relative to the centre for now

  std::vector<Vec3> shift(x.size());
  CellGrid grid;
  for (;;) {
    if (result.iterations % kPackingPollSweeps == 0) {
      if (params.cancelled && params.cancelled()) {
        result.cancelled = true;
        break;
      }
      if (params.on_sweep) params.on_sweep(result.iterations, result.max_overlap_m);
    }
    grid.Build(x.data(), x.size(), contact);
    std::fill(shift.begin(), shift.end(), Vec3{});
    double max_overlap = 0.0;
    grid.ForEachPair([&](std::uint32_t i, std::uint32_t j, double d) {
      const double overlap = contact - d;
      if (overlap <= 0.0) return;
      max_overlap = std::max(max_overlap, overlap);
      // Coincident centres (probability ~0) separate along +x, deterministically.
      const Vec3 n = d > 0.0 ? (x[i] - x[j]) / d : Vec3{1.0, 0.0, 0.0};
      const Vec3 push = (0.5 * kPushFactor * overlap) * n;
      shift[i] += push;
      shift[j] -= push;
    });
    result.max_overlap_m = max_overlap;
    if (max_overlap < params.overlap_tolerance_m) {
      result.converged = true;
      break;
    }
    if (result.iterations >= params.max_iterations) break;
    ++result.iterations;
    for (std::size_t k = 0; k < x.size(); ++k) {
      x[k] += shift[k];
      const double dist = Norm(x[k]);
      if (dist > inner) x[k] = (inner / dist) * x[k];  // back onto the envelope
    }
  }
  for (Vec3& p : x) p += params.center_m;
  return result;
}

}  // namespace bpmcal
