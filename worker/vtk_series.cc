#include "worker/vtk_series.h"

#include <utility>

#include "absl/strings/str_cat.h"

namespace bpmcal::worker {
namespace {

// Upper bound of the three .pvd files listing `n` snapshots: a header and footer of < 200
// bytes, and per snapshot one DataSet line of < 120 bytes (a time of at most 24 characters,
// a file name of at most 20) in each of the three.
size_t PvdBytes(size_t n) { return 3 * (200 + 120 * n); }

}  // namespace

void VtkSeries::Keep(std::vector<VtkFile> files, size_t size, double time_s) {
  bytes_ += size;
  times_s_.push_back(time_s);
  for (VtkFile& f : files) {
    files_.push_back({absl::StrCat("vtk/", f.name), "vtk", std::move(f.text)});
  }
}

void VtkSeries::Add(const Snapshot& snapshot) {
  // Numbered as the next kept one: once full, only the end (this or the held tail) follows.
  std::vector<VtkFile> files = RenderVtkSnapshot(snapshot, kept());
  size_t size = 0;
  for (const VtkFile& f : files) size += f.text.size();
  // Room for one more snapshot of this size (the final state) unless this one is the end.
  const size_t reserve = snapshot.final ? 0 : size;
  if (!full_ && bytes_ + size + reserve + PvdBytes(times_s_.size() + 2) <= budget_) {
    Keep(std::move(files), size, snapshot.time_s);
    return;
  }
  full_ = true;
  if (snapshot.final) {
    if (tail_) ++dropped_;  // the end is this one, not the held snapshot
    tail_.reset();
    if (bytes_ + size + PvdBytes(times_s_.size() + 1) <= budget_) {
      Keep(std::move(files), size, snapshot.time_s);
    } else {
      ++dropped_;
    }
    return;
  }
  // The run emits no final snapshot when its last interval snapshot fell on the stop, so the
  // latest dropped one is held: it is the end if no final one follows.
  if (tail_) ++dropped_;
  tail_ = Tail{std::move(files), size, snapshot.time_s};
}

std::vector<JobFile> VtkSeries::Finish() {
  if (tail_) {
    if (bytes_ + tail_->size + PvdBytes(times_s_.size() + 1) <= budget_) {
      Keep(std::move(tail_->files), tail_->size, tail_->time_s);
    } else {
      ++dropped_;
    }
    tail_.reset();
  }
  std::vector<JobFile> out = std::move(files_);
  if (times_s_.empty()) return out;
  for (VtkFile& f : RenderVtkCollections(times_s_)) {
    out.push_back({absl::StrCat("vtk/", f.name), "vtk", std::move(f.text)});
  }
  return out;
}

}  // namespace bpmcal::worker
