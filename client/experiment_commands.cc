#include "client/experiment_commands.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <system_error>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/exit_codes.h"
#include "client/format.h"
#include "common/experiment/import.h"
#include "common/formats/spec_file.h"
#include "common/formats/text_file.h"

namespace bpmcal::client {
namespace {

namespace fs = std::filesystem;

const std::set<std::string> kValueFlags = {
    "--id",         "--out",          "--kind",      "--force-unit",       "--distance-unit",
    "--time-col",   "--distance-col", "--force-col", "--rep-col",          "--delimiter",
    "--height-mm",  "--die-mm",       "--weight",    "--probe-speed-mm-s", "--start-window",
    "--start-rise", "--grid-points"};

struct Parsed {
  std::vector<std::string> positional;
  std::map<std::string, std::string> values;
  bool help = false;
};

// "--flag value" or "--flag=value"; an error text for a usage error, "" when fine.
std::string Parse(const std::vector<std::string>& args, Parsed& p) {
  for (size_t i = 0; i < args.size(); ++i) {
    std::string a = args[i];
    if (a == "--help" || a == "-h") {
      p.help = true;
      continue;
    }
    if (a.rfind("--", 0) != 0) {
      p.positional.push_back(a);
      continue;
    }
    std::string value;
    const size_t eq = a.find('=');
    const bool inline_value = eq != std::string::npos;
    if (inline_value) {
      value = a.substr(eq + 1);
      a = a.substr(0, eq);
    }
    if (kValueFlags.count(a) == 0) return absl::StrCat(a, ": unknown flag");
    if (!inline_value) {
      if (i + 1 >= args.size()) return absl::StrCat(a, ": needs a value");
      value = args[++i];
    }
    p.values[a] = value;
  }
  return "";
}

// A positive finite number of the flag given in mm (returned in m), or an error text.
std::string Millimetres(const Parsed& p, const std::string& flag, double* metres) {
  auto it = p.values.find(flag);
  if (it == p.values.end()) return "";
  double v = 0;
  if (!absl::SimpleAtod(it->second, &v) || !(v > 0) || !std::isfinite(v)) {
    return absl::StrCat(flag, ": needs a length in mm > 0");
  }
  *metres = v * 1e-3;
  return "";
}

std::string Count(const Parsed& p, const std::string& flag, uint32_t min, uint32_t* n) {
  auto it = p.values.find(flag);
  if (it == p.values.end()) return "";
  if (!absl::SimpleAtoi(it->second, n) || *n < min) {
    return absl::StrCat(flag, ": needs an integer >= ", min);
  }
  return "";
}

// Builds the Experiment the flags describe; an error text for a usage error.
std::string BuildSpec(const Parsed& p, const fs::path& out_dir, v1::Experiment& e) {
  auto value = [&p](const std::string& flag) {
    auto it = p.values.find(flag);
    return it == p.values.end() ? std::string() : it->second;
  };
  e.set_id(value("--id"));
  const std::string kind = value("--kind");
  if (kind.empty() || kind == "single") {
    e.set_kind(v1::EXPERIMENT_KIND_SINGLE_BEAD);
  } else if (kind == "bed") {
    e.set_kind(v1::EXPERIMENT_KIND_BED);
  } else {
    return "--kind: single or bed";
  }
  v1::ExperimentSource& s = *e.mutable_source();
  const std::string force = value("--force-unit");
  if (force.empty() || force == "N") {
    s.set_force_unit(v1::FORCE_UNIT_NEWTON);
  } else if (force == "gf") {
    s.set_force_unit(v1::FORCE_UNIT_GRAM_FORCE);
  } else {
    return "--force-unit: N or gf";
  }
  const std::string length = value("--distance-unit");
  if (length.empty() || length == "mm") {
    s.set_distance_unit(v1::LENGTH_UNIT_MILLIMETRE);
  } else if (length == "m") {
    s.set_distance_unit(v1::LENGTH_UNIT_METRE);
  } else if (length == "um") {
    s.set_distance_unit(v1::LENGTH_UNIT_MICROMETRE);
  } else {
    return "--distance-unit: mm, m or um";
  }
  s.set_time_column(value("--time-col").empty() ? "Time" : value("--time-col"));
  s.set_distance_column(value("--distance-col").empty() ? "Distance" : value("--distance-col"));
  s.set_force_column(value("--force-col").empty() ? "Force" : value("--force-col"));
  s.set_repetition_column(value("--rep-col"));
  s.set_delimiter(value("--delimiter"));
  if (!s.delimiter().empty() && s.delimiter() != "," && s.delimiter() != ";") {
    return "--delimiter: \",\" or \";\"";
  }
  uint32_t window = 5, rise = 0, grid = 200;
  for (auto e : {Count(p, "--start-window", 1, &window), Count(p, "--start-rise", 1, &rise),
                 Count(p, "--grid-points", 2, &grid)}) {
    if (!e.empty()) return e;
  }
  s.set_start_window(window);
  s.set_start_rise_points(rise > 0 ? rise : window);
  s.set_grid_points(grid);
  double h = 0, d = 0, speed = 0;
  if (auto m = Millimetres(p, "--height-mm", &h); !m.empty()) return m;
  if (auto m = Millimetres(p, "--die-mm", &d); !m.empty()) return m;
  if (auto m = Millimetres(p, "--probe-speed-mm-s", &speed); !m.empty()) return m;
  e.set_initial_height_m(h);
  e.set_die_diameter_m(d);
  e.set_probe_speed_m_s(speed);
  double weight = 1.0;
  if (const std::string w = value("--weight");
      !w.empty() && (!absl::SimpleAtod(w, &weight) || !(weight >= 0) || !std::isfinite(weight))) {
    return "--weight: needs a number >= 0";
  }
  e.set_weight(weight);
  // Paths relative to the experiment file's folder (experiment.proto: relative paths are
  // relative to the file that names them).
  for (const std::string& f : p.positional) {
    std::error_code ec;
    fs::path abs = fs::weakly_canonical(fs::absolute(f), ec);
    if (ec) abs = fs::absolute(f).lexically_normal();
    const fs::path rel = abs.lexically_relative(out_dir);
    s.add_files(rel.empty() ? abs.string() : rel.string());
  }
  return "";
}

int Import(const Parsed& p, std::ostream& out, std::ostream& err) {
  auto usage = [&err](const std::string& m) {
    err << "bpmcal experiment import: " << m << " (see bpmcal experiment --help)\n";
    return kExitUsage;
  };
  if (p.positional.empty()) return usage("needs at least one CSV file");
  if (p.values.count("--id") == 0) return usage("--id ID is required");
  if (p.values.count("--out") == 0) return usage("--out FILE is required");
  // Canonical (symlinks resolved) so that "../x.csv" from the output folder means the file.
  std::error_code ec;
  const fs::path out_file = fs::weakly_canonical(fs::absolute(p.values.at("--out")), ec);
  if (ec || !fs::is_directory(out_file.parent_path())) {
    err << "bpmcal experiment import: --out " << p.values.at("--out")
        << ": its folder does not exist\n";
    return kExitOutput;
  }
  v1::Experiment spec;
  if (std::string e = BuildSpec(p, out_file.parent_path(), spec); !e.empty()) return usage(e);
  absl::StatusOr<v1::Experiment> experiment = ImportExperiment(spec, out_file.parent_path());
  if (!experiment.ok()) {
    err << "bpmcal experiment import: " << experiment.status().message() << "\n";
    return ExitCodeFor(experiment.status());
  }
  if (absl::Status w = WriteTextFile(out_file.string(), bpmcal::ToJson(*experiment)); !w.ok()) {
    err << "bpmcal experiment import: " << w.message() << "\n";
    return kExitOutput;
  }
  const v1::ExperimentCurve& c = experiment->curve();
  double peak = 0;
  for (double m : c.mean()) peak = std::max(peak, m);
  const bool bed = experiment->kind() == v1::EXPERIMENT_KIND_BED;
  out << absl::StrFormat(
      "%s: %d repetitions, %d grid points over %s 0 .. %.6g %s, peak mean %.6g %s; sha256 %s; "
      "wrote %s\n",
      experiment->id(), experiment->repetitions_size(), c.x_size(), bed ? "strain" : "displacement",
      bed ? c.x(c.x_size() - 1) : c.x(c.x_size() - 1) * 1e3, bed ? "" : "mm", peak,
      bed ? "Pa" : "N", experiment->content_hash(), p.values.at("--out"));
  return kExitOk;
}

}  // namespace

std::string ExperimentUsage() {
  return R"(bpmcal experiment: instrument curves for calibration campaigns (no coordinator needed).

Usage:
  bpmcal experiment import FILES... --id ID --out EXPERIMENT.json
         [--kind single|bed] [--force-unit N|gf] [--distance-unit mm|m|um]
         [--time-col T] [--distance-col D] [--force-col F] [--rep-col R] [--delimiter ,|;]
         [--height-mm H --die-mm D] [--weight W] [--probe-speed-mm-s V]
         [--start-window N] [--start-rise N] [--grid-points N]
      Read instrument CSVs (one per repetition, or one with a repetition column R), detect
      each repetition's start (running average of force over N points, default 5, rising
      over --start-rise points, default N), average them onto --grid-points (default 200)
      points: mean and standard deviation. Beds (--kind bed) need --height-mm and --die-mm:
      strain = displacement / H, stress = force / (pi D^2 / 4). Column names default to
      Time, Distance, Force (case-insensitive); the delimiter is detected. Writes the
      Experiment as protobuf JSON (SI units; file paths relative to its folder) and prints
      a summary with the content hash. See docs/experiments.md.

Exit codes: 0 written, 2 usage error, 3 a file or value refused (file, line and reason
printed), 9 the output file could not be written.
)";
}

int RunExperimentCommand(const std::vector<std::string>& args, std::ostream& out,
                         std::ostream& err) {
  try {
    Parsed p;
    if (std::string e = Parse(args, p); !e.empty()) {
      err << "bpmcal experiment: " << e << " (see bpmcal experiment --help)\n";
      return kExitUsage;
    }
    if (p.help || p.positional.empty()) {
      (p.help ? out : err) << ExperimentUsage();
      return p.help ? kExitOk : kExitUsage;
    }
    const std::string sub = p.positional.front();
    p.positional.erase(p.positional.begin());
    if (sub == "import") return Import(p, out, err);
    err << "bpmcal experiment: unknown subcommand \"" << sub
        << "\" (see bpmcal experiment --help)\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    err << "bpmcal experiment: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
}

}  // namespace bpmcal::client
