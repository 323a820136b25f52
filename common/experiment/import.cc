#include "common/experiment/import.h"

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "common/experiment/content_hash.h"
#include "common/experiment/grid.h"
#include "common/experiment/records.h"
#include "common/experiment/start_detection.h"

namespace bpmcal {
namespace {

constexpr uint32_t kDefaultStartWindow = 5;
constexpr uint32_t kDefaultGridPoints = 200;

absl::Status CheckFields(const v1::Experiment& e) {
  auto bad = [](absl::string_view field, absl::string_view reason) {
    return absl::InvalidArgumentError(absl::StrCat("experiment.", field, ": ", reason));
  };
  if (e.id().empty()) return bad("id", "missing");
  for (char c : e.id()) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '.' && c != '-') {
      return bad("id", absl::StrCat("\"", e.id(), "\" may hold only A-Z a-z 0-9 _ . -"));
    }
  }
  if (e.source().files().empty()) return bad("source.files", "no CSV file named");
  if (!std::isfinite(e.weight()) || e.weight() < 0) return bad("weight", "must be finite and >= 0");
  if (e.source().grid_points() == 1) return bad("source.grid_points", "must be at least 2");
  if (e.kind() == v1::EXPERIMENT_KIND_BED) {
    if (!(e.initial_height_m() > 0) || !std::isfinite(e.initial_height_m())) {
      return bad("initial_height_m", "a bed needs its initial height > 0 (m)");
    }
    if (!(e.die_diameter_m() > 0) || !std::isfinite(e.die_diameter_m())) {
      return bad("die_diameter_m", "a bed needs its die diameter > 0 (m)");
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<std::string> ReadFile(const std::filesystem::path& path, const std::string& name) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::InvalidArgumentError(absl::StrCat(name, ": cannot open the file"));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return absl::InvalidArgumentError(absl::StrCat(name, ": read error"));
  return text.str();
}

}  // namespace

absl::StatusOr<v1::Experiment> ImportExperiment(const v1::Experiment& experiment,
                                                const std::filesystem::path& base_dir) {
  if (absl::Status s = CheckFields(experiment); !s.ok()) return s;
  const v1::ExperimentSource& source = experiment.source();
  const uint32_t window = source.start_window() > 0 ? source.start_window() : kDefaultStartWindow;
  const uint32_t rise = source.start_rise_points() > 0 ? source.start_rise_points() : window;
  const bool bed = experiment.kind() == v1::EXPERIMENT_KIND_BED;
  // Bed: strain = displacement / H0, stress = F / (pi D^2 / 4) (physics.md §3).
  const double x_scale = bed ? 1.0 / experiment.initial_height_m() : 1.0;
  const double y_scale =
      bed ? 4.0 / (std::numbers::pi * experiment.die_diameter_m() * experiment.die_diameter_m())
          : 1.0;

  v1::Experiment out = experiment;
  out.clear_repetitions();
  out.clear_curve();
  out.clear_content_hash();
  std::vector<experiment::Series> series;
  for (const std::string& file : source.files()) {
    const std::filesystem::path path =
        std::filesystem::path(file).is_absolute() ? std::filesystem::path(file) : base_dir / file;
    const std::string name = path.lexically_normal().string();
    absl::StatusOr<std::string> text = ReadFile(path, name);
    if (!text.ok()) return text.status();
    auto records = experiment::ReadRecords(*text, name, source);
    if (!records.ok()) return records.status();
    for (experiment::RawRecord& r : *records) {
      absl::StatusOr<size_t> start = experiment::DetectStart(r.force_n, window, rise);
      if (!start.ok()) {
        return absl::InvalidArgumentError(absl::StrCat(
            r.source, ":", r.lines.front(), "-", r.lines.back(), ": ", start.status().message()));
      }
      v1::Repetition* rep = out.add_repetitions();
      // The source label uses the name as given, so the stored experiment does not depend on
      // the directory it was imported from.
      rep->set_source(r.source.replace(0, name.size(), file));
      rep->set_start_index(static_cast<uint32_t>(*start));
      experiment::Series s;
      const double d0 = r.distance_m[*start];
      for (size_t i = *start; i < r.force_n.size(); ++i) {
        rep->add_time_s(r.time_s[i]);
        rep->add_displacement_m(r.distance_m[i] - d0);
        rep->add_force_n(r.force_n[i]);
        s.x.push_back((r.distance_m[i] - d0) * x_scale);
        s.y.push_back(r.force_n[i] * y_scale);
      }
      if (s.x.back() <= 0.0) {
        return absl::InvalidArgumentError(absl::StrCat(
            r.source, ":", r.lines[*start], ": the distance does not advance after the start"));
      }
      series.push_back(std::move(s));
    }
  }
  const uint32_t points = source.grid_points() > 0 ? source.grid_points() : kDefaultGridPoints;
  absl::StatusOr<v1::ExperimentCurve> curve = experiment::AverageOnGrid(series, points);
  if (!curve.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("experiment ", experiment.id(), ": ", curve.status().message()));
  }
  *out.mutable_curve() = *std::move(curve);
  out.set_content_hash(experiment::ContentHash(out));
  return out;
}

}  // namespace bpmcal
