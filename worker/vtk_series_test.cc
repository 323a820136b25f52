// VtkSeries' budget rule (worker/vtk_series.h) on synthetic snapshots of equal size S: the
// expected counts follow from the rule by hand (see each test).
#include "worker/vtk_series.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace bpmcal::worker {
namespace {

// Three particles, no bonds, no walls; times 1.5, 2.5, ... s and steps 1..9 keep every
// rendered snapshot the same size (same number of characters).
struct Scene {
  std::vector<double> x = {0, 0, 0, 1e-3, 0, 0, 0, 1e-3, 0};
  std::vector<double> v = std::vector<double>(9, 0.0), f = std::vector<double>(9, 0.0);
  std::vector<double> r = {5e-4, 5e-4, 5e-4};
  std::vector<std::uint32_t> agg = {0, 0, 0};
  Snapshot At(int k, bool final) const {
    Snapshot s;
    s.step = k + 1;
    s.time_s = 1.5 + k;
    s.particle_count = 3;
    s.position_xyz = x.data();
    s.velocity_xyz = v.data();
    s.force_xyz = f.data();
    s.radius = r.data();
    s.agglomerate = agg.data();
    s.final = final;
    return s;
  }
  size_t Size() const {
    size_t n = 0;
    for (const VtkFile& file : RenderVtkSnapshot(At(0, false), 0)) n += file.text.size();
    return n;
  }
};

// The times listed in the particles.pvd among `files`.
std::vector<std::string> PvdTimes(const std::vector<JobFile>& files) {
  std::vector<std::string> out;
  for (const JobFile& f : files) {
    if (f.name != "vtk/particles.pvd") continue;
    for (size_t at = f.bytes.find("timestep=\""); at != std::string::npos;
         at = f.bytes.find("timestep=\"", at + 1)) {
      const size_t v = at + 10;
      out.push_back(f.bytes.substr(v, f.bytes.find('"', v) - v));
    }
  }
  return out;
}

size_t Total(const std::vector<JobFile>& files) {
  size_t n = 0;
  for (const JobFile& f : files) n += f.bytes.size();
  return n;
}

TEST(VtkSeries, EverythingFitsALargeBudget) {
  Scene scene;
  VtkSeries series(size_t{64} << 20);
  for (int k = 0; k < 4; ++k) series.Add(scene.At(k, k == 3));
  EXPECT_EQ(series.kept(), 4);
  EXPECT_EQ(series.dropped(), 0);
  const std::vector<JobFile> files = series.Finish();
  ASSERT_EQ(files.size(), 4u * 3 + 3);  // three .vtp per snapshot, three .pvd
  EXPECT_EQ(files[0].name, "vtk/particles_000000.vtp");
  EXPECT_EQ(files[0].kind, "vtk");
  EXPECT_EQ(files.back().name, "vtk/walls.pvd");
  EXPECT_EQ(PvdTimes(files), (std::vector<std::string>{"1.5", "2.5", "3.5", "4.5"}));
}

TEST(VtkSeries, OverBudgetKeepsTheFirstSnapshotsAndTheEnd) {
  // Budget 4 S + PvdBytes(5) (PvdBytes(n) = 3 (200 + 120 n), vtk_series.cc). Interval snapshot
  // number `kept` is kept while (kept + 2) S + PvdBytes(kept + 2) <= budget: kept = 0, 1, 2
  // pass, the 4th fails (5 S + PvdBytes(5)); snapshots 3, 4, 5 are dropped; the final one
  // needs 4 S + PvdBytes(4) and is kept.
  Scene scene;
  const size_t s = scene.Size();
  const size_t budget = 4 * s + 3 * (200 + 120 * 5);
  VtkSeries series(budget);
  for (int k = 0; k < 6; ++k) series.Add(scene.At(k, false));
  series.Add(scene.At(6, true));
  EXPECT_EQ(series.kept(), 4);
  EXPECT_EQ(series.dropped(), 3);
  const std::vector<JobFile> files = series.Finish();
  EXPECT_EQ(PvdTimes(files), (std::vector<std::string>{"1.5", "2.5", "3.5", "7.5"}));
  EXPECT_LE(Total(files), budget);
  // The end is numbered right after the prefix, so the .pvd names existing files.
  EXPECT_EQ(files[9].name, "vtk/particles_000003.vtp");
}

TEST(VtkSeries, WithoutAFinalSnapshotTheLatestDroppedOneIsTheEnd) {
  // A run whose last interval snapshot fell on its stop sends no final one: same budget as
  // above, 7 interval snapshots; 0-2 kept, 3-5 dropped, 6 held and kept as the end.
  Scene scene;
  const size_t budget = 4 * scene.Size() + 3 * (200 + 120 * 5);
  VtkSeries series(budget);
  for (int k = 0; k < 7; ++k) series.Add(scene.At(k, false));
  const std::vector<JobFile> files = series.Finish();
  EXPECT_EQ(PvdTimes(files), (std::vector<std::string>{"1.5", "2.5", "3.5", "7.5"}));
  EXPECT_EQ(series.dropped(), 3);
  EXPECT_LE(Total(files), budget);
}

TEST(VtkSeries, ABudgetBelowOneSnapshotKeepsNothing) {
  Scene scene;
  VtkSeries series(scene.Size() / 2);
  series.Add(scene.At(0, false));
  series.Add(scene.At(1, true));
  EXPECT_TRUE(series.Finish().empty());
  EXPECT_EQ(series.kept(), 0);
  EXPECT_EQ(series.dropped(), 2);
}

}  // namespace
}  // namespace bpmcal::worker
