// A job's VTK snapshots kept in memory within a byte budget, for upload as job artifacts:
// the same files `bpmcal-sim run --vtk` writes (solver/io/vtk_writer.h), named "vtk/<file>".
//
// Budget rule: snapshots are kept in order while the files so far, this snapshot, room for one
// more of its size (the final state) and the three .pvd collections fit the budget. Once one is
// dropped, every later interval snapshot is dropped too, but the final state (Snapshot::final)
// is kept whenever it fits: a series over budget is its first snapshots plus the end, never
// a random subset. (When the run's last interval snapshot fell on its stop there is no final
// one: the latest dropped snapshot is then kept as the end, if it fits.) The .pvd files list the
// kept snapshots with their model times. Not thread-safe (one run owns it).
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "solver/io/vtk_writer.h"
#include "solver/scenario/run.h"
#include "worker/job_runner.h"

namespace bpmcal::worker {

class VtkSeries {
 public:
  explicit VtkSeries(size_t budget_bytes) : budget_(budget_bytes) {}

  // Renders `snapshot` and keeps it or drops it by the budget rule.
  void Add(const Snapshot& snapshot);

  // The kept snapshots' .vtp files, then particles.pvd, bonds.pvd and walls.pvd (none when
  // nothing was kept). Call once, after the run.
  std::vector<JobFile> Finish();

  int kept() const { return static_cast<int>(times_s_.size()); }
  int dropped() const { return dropped_; }
  size_t bytes() const { return bytes_; }  // of the kept .vtp files

 private:
  struct Tail {
    std::vector<VtkFile> files;
    size_t size = 0;
    double time_s = 0.0;
  };
  void Keep(std::vector<VtkFile> files, size_t size, double time_s);

  const size_t budget_;
  size_t bytes_ = 0;
  int dropped_ = 0;
  bool full_ = false;
  std::vector<double> times_s_;
  std::vector<JobFile> files_;
  std::optional<Tail> tail_;  // the latest dropped interval snapshot (maybe the end state)
};

}  // namespace bpmcal::worker
