// bpmcal-sim: the local solver command (no server). See Usage() for the interface and exit codes.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "common/base/version.h"
#include "common/formats/limits.h"
#include "common/formats/result_writers.h"
#include "common/formats/spec_file.h"
#include "common/formats/staged_dir.h"
#include "solver/cli/bed_command.h"
#include "solver/cli/plot_command.h"
#include "solver/io/musen_import.h"
#include "solver/io/progress.h"
#include "solver/io/vtk_writer.h"
#include "solver/scenario/rate_check.h"
#include "solver/scenario/run.h"
#include "solver/structure/agglomerate.h"
#if defined(BPMCAL_WITH_CUDA)
#include "solver/backend/cuda/cuda_backend.h"
#endif

namespace bpmcal {
namespace {

// Exit codes (also printed by --help; scripts rely on them).
enum ExitCode {
  kOk = 0,
  kInternal = 1,     // unexpected failure (a bug)
  kUsage = 2,        // bad command line
  kBadInput = 3,     // unreadable / invalid spec, scene or scenario file, or unstable Δt
  kRunFailed = 4,    // the simulation diverged or failed
  kCancelled = 5,    // interrupted by SIGINT / SIGTERM
  kOutputError = 6,  // the output cannot be written (exists without --overwrite, permissions)
};

constexpr char kUsageText[] = R"(bpmcal-sim — run DEM-BPM simulations locally (no server)

usage:
  bpmcal-sim generate SCENE_OR_AGGLOMERATE.json --out SCENE.json
      Expand scene.agglomerate (of a scene, a bare AgglomerateSpec or a spec file) into explicit
      particles and bonds; write the scene as JSON and print the structure statistics.
  bpmcal-sim run SPEC.json [--scenario SCENARIO.json] --out DIR [--threads N] [--vtk]
                 [--vtk-interval SECONDS] [--overwrite] [--quiet] [--backend cpu|cuda]
                 [--device N]
      Run a simulation. SPEC.json is a SimulationSpec {"scene", "scenario"}; with --scenario it
      is a scene file and the scenario comes from SCENARIO.json. Writes into DIR: curve.csv,
      bond_stats.csv, summary.json, spec.json (the input), states.csv + walls.csv (dynamic
      runs) and with --vtk vtk/{particles,bonds,walls}.pvd: ParaView time series (model time)
      of vtk/*_NNNNNN.vtp snapshots, the last one at the stop.
      DIR appears only when complete (built in a hidden sibling, then renamed).
      --threads N      most OpenMP threads (0 = the usable cores); a run takes one per 2000
                       particles + bonds, never more than the cores; results do not
                       depend on it
      --backend B      cpu (default) or cuda (needs a build with CUDA and a GPU); --device N
                       picks the GPU (default 0); summary.json names backend and device
      --vtk            write snapshots every scenario.outputs.vtk_interval_s (or --vtk-interval)
      --overwrite      replace an existing, non-empty DIR
      --quiet          no progress output
  bpmcal-sim validate SPEC.json [--scenario SCENARIO.json]
      Check the files (parse + validation) and print the recommended time step.
  bpmcal-sim import musen SCENE.txt [--script SCRIPT.txt] --out SPEC.json [--allow-unmapped]
      Convert a MUSEN text scene export (and a CMusen simulator script) into a spec file
      (docs/musen.md). MUSEN settings without an equivalent are listed; the import then fails
      with exit code 3 unless --allow-unmapped (the spec holds the documented fallback).
  bpmcal-sim rate-check SPEC.json [--scenario SCENARIO.json] [--factors 1,10,100]
                 [--prefix-fraction F] [--max-r2-loss L] [--threads N]
      Run a compaction at the experimental piston speed times each factor and compare the
      force curves with R^2 against the slowest (docs/validation.md). --prefix-fraction F runs
      every speed only over the first fraction F of the stop displacement (stated in the
      output). Reports the largest factor whose R^2 loss stays <= L (default 1e-3).
  bpmcal-sim plot DIR [--out PLOTDIR]
      Draw DIR's curves as PNG and SVG into PLOTDIR (default DIR/plots): force-displacement,
      stress-strain (beds), bond states and the bond-stress heat map. Runs bpmcal-plot
      (python3 + matplotlib: scripts/install-deps.sh); its exit code, or 1 if it is missing.
  bpmcal-sim bed prepare BED.json --out DIR [--threads N] [--overwrite] [--quiet]
                         [--backend cpu|cuda] [--device N]
      Prepare a packed bed (a BedSpec): place the beads in the die, settle them under gravity
      with elastic bonds until the kinetic energy per particle is below the threshold. Writes
      DIR/bed.bpmbed (the bed file), DIR/bed.json (height H0 and its 95th percentile, settling
      facts, SHA-256, wall time) and DIR/bed-spec.json.
  bpmcal-sim bed compact SPEC.json --bed DIR/bed.bpmbed --out DIR [run's options]
      Compact a prepared bed: SPEC.json's scene holds only materials and laws, the bed gives
      particles, bonds and the die; die diameter and H0 come from the bed unless set. Writes
      what run writes, plus bead_deformation.csv.
  bpmcal-sim --help | --version

Progress goes to stderr: a bar on a terminal, a plain line every 5 s otherwise.
File format: docs/scene-format.md.

exit codes:
  0 success                 3 bad input file (named with the field and reason)
  1 internal error          4 simulation diverged or failed
  2 usage error             5 interrupted (SIGINT/SIGTERM); nothing is left behind
                            6 output cannot be written
)";

volatile std::sig_atomic_t g_interrupted = 0;

extern "C" void OnSignal(int sig) {
  g_interrupted = 1;
  std::signal(sig, SIG_DFL);  // a second Ctrl-C kills at once
}

int Usage(const std::string& error) {
  std::fprintf(stderr, "bpmcal-sim: %s\nrun 'bpmcal-sim --help' for usage\n", error.c_str());
  return kUsage;
}

int Fail(const absl::Status& status, int code) {
  std::fprintf(stderr, "bpmcal-sim: %s\n", std::string(status.message()).c_str());
  return code;
}

struct Args {
  std::string command;
  std::vector<std::string> positional;
  std::string out, scenario, bed;
  std::string script, factors;  // import musen --script; rate-check --factors
  bool allow_unmapped = false;
  double prefix_fraction = 1.0, max_r2_loss = 1e-3;
  int threads = 0;
  std::string backend = "cpu";
  int device = 0;
  bool vtk = false, overwrite = false, quiet = false;
  double vtk_interval_s = 0.0;
};

// --backend/--device into options.backend (unset = the CPU backend). FailedPrecondition when
// cuda is asked of a build without the CUDA backend.
absl::Status SelectBackend(const Args& a, RunOptions* options) {
  if (a.backend != "cuda") return absl::OkStatus();
#if defined(BPMCAL_WITH_CUDA)
  const int device = a.device;
  options->backend = [device](const SystemSpec& s, const BackendOptions& b) {
    BackendOptions o = b;
    o.device = device;
    return CreateCudaBackend(s, o);
  };
  return absl::OkStatus();
#else
  (void)options;
  return absl::FailedPreconditionError(
      "--backend cuda: this bpmcal-sim was built without the CUDA backend");
#endif
}

// Parses argv; returns an error text for a usage error, "" on success.
std::string Parse(int argc, char** argv, Args& a) {
  for (int k = 1; k < argc; ++k) {
    const std::string arg = argv[k];
    auto value = [&](std::string& into) -> bool {
      if (k + 1 >= argc) return false;
      into = argv[++k];
      return true;
    };
    std::string v;
    if (arg == "--out") {
      if (!value(a.out)) return "--out needs a value";
    } else if (arg == "--bed") {
      if (!value(a.bed)) return "--bed needs a value";
    } else if (arg == "--scenario") {
      if (!value(a.scenario)) return "--scenario needs a value";
    } else if (arg == "--threads") {
      if (!value(v) || !absl::SimpleAtoi(v, &a.threads) || a.threads < 0)
        return "--threads needs an integer >= 0";
    } else if (arg == "--backend") {
      if (!value(a.backend) || (a.backend != "cpu" && a.backend != "cuda"))
        return "--backend needs cpu or cuda";
    } else if (arg == "--device") {
      if (!value(v) || !absl::SimpleAtoi(v, &a.device) || a.device < 0)
        return "--device needs an integer >= 0";
    } else if (arg == "--vtk-interval") {
      if (!value(v) || !absl::SimpleAtod(v, &a.vtk_interval_s) || !(a.vtk_interval_s > 0))
        return "--vtk-interval needs a time in s > 0";
      a.vtk = true;
    } else if (arg == "--script") {
      if (!value(a.script)) return "--script needs a value";
    } else if (arg == "--allow-unmapped") {
      a.allow_unmapped = true;
    } else if (arg == "--factors") {
      if (!value(a.factors)) return "--factors needs a list like 1,10,100";
    } else if (arg == "--prefix-fraction") {
      if (!value(v) || !absl::SimpleAtod(v, &a.prefix_fraction) ||
          !(a.prefix_fraction > 0 && a.prefix_fraction <= 1))
        return "--prefix-fraction needs a number in (0, 1]";
    } else if (arg == "--max-r2-loss") {
      if (!value(v) || !absl::SimpleAtod(v, &a.max_r2_loss) || !(a.max_r2_loss >= 0))
        return "--max-r2-loss needs a number >= 0";
    } else if (arg == "--vtk") {
      a.vtk = true;
    } else if (arg == "--overwrite") {
      a.overwrite = true;
    } else if (arg == "--quiet" || arg == "-q") {
      a.quiet = true;
    } else if (arg.size() > 1 && arg[0] == '-') {
      return "unknown option " + arg;
    } else if (a.command.empty()) {
      a.command = arg;
    } else {
      a.positional.push_back(arg);
    }
  }
  return "";
}

void PrintStats(const v1::StructureStats& s) {
  // An explicit scene has no solid fraction (no envelope): the field is then left out.
  const std::string phi =
      s.has_solid_fraction() ? absl::StrFormat("  solid fraction %.4f", s.solid_fraction()) : "";
  std::printf(
      "particles %u  bonds %u  mean coordination %.3f%s  largest overlap "
      "%.3g m  packing %u sweeps (%s)\n",
      s.particles(), s.bonds(), s.mean_coordination(), phi.c_str(), s.max_overlap_m(),
      s.packing_iterations(), s.packing_converged() ? "converged" : "NOT converged: limit hit");
}

absl::StatusOr<v1::SimulationSpec> LoadInputs(const Args& a) {
  if (!a.bed.empty()) return LoadBedCompaction(a.positional[0], a.bed);
  return a.scenario.empty() ? LoadSpecFile(a.positional[0])
                            : LoadSceneAndScenario(a.positional[0], a.scenario);
}

int Generate(const Args& a) {
  if (a.positional.size() != 1) return Usage("generate needs exactly one input file");
  if (a.out.empty()) return Usage("generate needs --out SCENE.json");
  absl::StatusOr<v1::Scene> scene = LoadSceneFile(a.positional[0]);
  if (!scene.ok()) return Fail(scene.status(), kBadInput);
  v1::StructureStats stats;
  absl::StatusOr<v1::Scene> expanded = ExpandAgglomerate(*scene, &stats);
  if (!expanded.ok())
    return Fail(absl::InvalidArgumentError(
                    absl::StrCat(a.positional[0], ": ", expanded.status().message())),
                kBadInput);
  if (absl::Status st = WriteFileAtomically(a.out, ToJson(*expanded)); !st.ok())
    return Fail(st, kOutputError);
  PrintStats(stats);
  std::printf("wrote %s\n", a.out.c_str());
  return kOk;
}

int Validate(const Args& a) {
  if (a.positional.size() != 1) return Usage("validate needs exactly one input file");
  absl::StatusOr<v1::SimulationSpec> spec = LoadInputs(a);
  if (!spec.ok()) return Fail(spec.status(), kBadInput);
  v1::StructureStats stats;
  absl::StatusOr<v1::Scene> prepared = PrepareScene(spec->scene(), &stats);
  if (!prepared.ok())
    return Fail(absl::InvalidArgumentError(
                    absl::StrCat(a.positional[0], ": ", prepared.status().message())),
                kBadInput);
  PrintStats(stats);
  std::printf("time step %.4g s, recommended %.4g s\nOK\n", spec->scenario().time_step_s(),
              RecommendedTimeStep(*prepared));
  return kOk;
}

int Run(const Args& a) {
  if (a.positional.size() != 1) return Usage("run needs exactly one spec (or scene) file");
  if (a.out.empty()) return Usage("run needs --out DIR");
  absl::StatusOr<v1::SimulationSpec> spec = LoadInputs(a);
  if (!spec.ok()) return Fail(spec.status(), kBadInput);
  const std::string input_json = ToJson(*spec);  // spec.json records the input as given
  // From here on an interrupt must go through cancellation, so the staged folder is removed.
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  v1::Outputs* outputs = spec->mutable_scenario()->mutable_outputs();
  if (a.vtk_interval_s > 0) outputs->set_vtk_interval_s(a.vtk_interval_s);
  if (a.vtk && !(outputs->vtk_interval_s() > 0))
    return Usage("--vtk needs scenario.outputs.vtk_interval_s > 0 or --vtk-interval SECONDS");
  if (!a.vtk) outputs->set_vtk_interval_s(0.0);  // snapshots only on request
  if (const ResourceEstimate e = EstimateResources(*spec); e.snapshots > kMaxSnapshots) {
    return Fail(absl::InvalidArgumentError(
                    absl::StrCat("scenario.outputs.vtk_interval_s: ", e.snapshots,
                                 " VTK snapshots, more than the limit ", kMaxSnapshots)),
                kBadInput);
  }

  absl::StatusOr<StagedDir> dir = StagedDir::Create(a.out, a.overwrite);
  if (!dir.ok()) return Fail(dir.status(), kOutputError);
  const std::string vtk_dir = dir->path() + "/vtk";
  absl::Status vtk_status;
  int vtk_index = 0;
  std::vector<double> vtk_times;  // model time of each snapshot, for the .pvd collections
  if (a.vtk) {
    std::error_code ec;
    if (!std::filesystem::create_directory(vtk_dir, ec) || ec)
      return Fail(absl::InternalError(vtk_dir + ": cannot create folder"), kOutputError);
  }

  ProgressPrinter progress(stderr, ProgressPrinter::ModeFor(stderr, a.quiet));
  RunOptions options;
  options.threads = a.threads;
  if (absl::Status st = SelectBackend(a, &options); !st.ok()) return Fail(st, kUsage);
  options.on_progress = [&](const RunProgress& p) { progress.Report(p); };
  options.cancelled = [] { return g_interrupted != 0; };
  if (a.vtk) {
    options.on_snapshot = [&](const Snapshot& s) {
      if (vtk_status.ok()) vtk_status = WriteVtkSnapshot(s, vtk_dir, vtk_index++);
      vtk_times.push_back(s.time_s);
    };
  }
  absl::StatusOr<v1::SimulationResult> result = RunSimulation(*spec, options);
  progress.Finish();
  if (!result.ok()) {
    switch (result.status().code()) {
      case absl::StatusCode::kCancelled:
        return Fail(absl::CancelledError("interrupted; no output written"), kCancelled);
      case absl::StatusCode::kInvalidArgument:
      case absl::StatusCode::kFailedPrecondition: {
        // Name the file that holds the field: with --scenario, scenario.* is in that file.
        const bool in_scenario =
            !a.scenario.empty() && absl::StartsWith(result.status().message(), "scenario");
        return Fail(
            absl::InvalidArgumentError(absl::StrCat(in_scenario ? a.scenario : a.positional[0],
                                                    ": ", result.status().message())),
            kBadInput);
      }
      default:
        return Fail(result.status(), kRunFailed);
    }
  }
  if (a.vtk && vtk_status.ok()) vtk_status = WriteVtkCollections(vtk_times, vtk_dir);
  if (!vtk_status.ok()) return Fail(vtk_status, kOutputError);

  std::vector<std::string> inputs = {a.positional[0]};
  if (!a.scenario.empty()) inputs.push_back(a.scenario);
  const std::string d = dir->path();
  absl::Status st = WriteCurveCsv(*result, d + "/curve.csv");
  if (st.ok()) st = WriteBondStatsCsv(*result, d + "/bond_stats.csv");
  if (st.ok()) st = WriteSummaryJson(*result, inputs, d + "/summary.json");
  if (st.ok()) st = WriteFileAtomically(d + "/spec.json", input_json);
  if (st.ok() && result->beads_size() > 0)
    st = WriteBeadDeformationCsv(*result, d + "/bead_deformation.csv");
  if (st.ok() && result->states_size() > 0)
    st = WriteStatesCsv(*result, d + "/states.csv", d + "/walls.csv");
  if (st.ok()) st = dir->Commit();
  if (!st.ok()) return Fail(st, kOutputError);

  const v1::RunFacts& f = result->facts();
  PrintStats(result->structure());
  std::printf("stop %s after %llu steps: model time %.6g s, wall time %.3g s (%.0f steps/s)\n",
              v1::StopReason_Name(f.stop_reason()).c_str(),
              static_cast<unsigned long long>(f.steps()), f.model_time_s(), f.wall_time_s(),
              f.steps_per_s());
  if (f.overlaps().contacts() > 0) {
    // Hertz is a small-strain law: say when a result rests on contacts far outside it.
    std::printf(
        "warning: %llu contacts exceeded overlap/radius %.3g (largest %.3g, first at t = %.6g s); "
        "Hertz is not valid there\n",
        static_cast<unsigned long long>(f.overlaps().contacts()), f.overlaps().threshold_ratio(),
        f.overlaps().max_ratio(), f.overlaps().first_time_s());
  }
  std::printf("wrote %s\n", a.out.c_str());
  return kOk;
}

int Import(const Args& a) {
  if (a.positional.size() != 2 || a.positional[0] != "musen")
    return Usage("import needs: musen SCENE.txt");
  if (a.out.empty()) return Usage("import needs --out SPEC.json");
  absl::StatusOr<MusenImport> imported = ImportMusenFiles(a.positional[1], a.script);
  if (!imported.ok()) return Fail(imported.status(), kBadInput);
  for (const std::string& n : imported->notes) std::printf("note: %s\n", n.c_str());
  for (const std::string& u : imported->unmapped) std::printf("UNMAPPED: %s\n", u.c_str());
  if (!imported->unmapped.empty() && !a.allow_unmapped) {
    return Fail(absl::InvalidArgumentError(absl::StrCat(
                    a.positional[1], ": ", imported->unmapped.size(),
                    " MUSEN setting(s) without an equivalent (listed above); nothing written. "
                    "--allow-unmapped writes the spec with the fallbacks of docs/musen.md")),
                kBadInput);
  }
  if (absl::Status st = ValidateSpec(imported->spec); !st.ok())
    return Fail(absl::InvalidArgumentError(
                    absl::StrCat(a.positional[1], ": imported spec: ", st.message())),
                kBadInput);
  if (absl::Status st = WriteFileAtomically(a.out, ToJson(imported->spec)); !st.ok())
    return Fail(st, kOutputError);
  const v1::Scene& s = imported->spec.scene();
  std::printf("particles %d  bonds %d  walls %d  materials %d  %s\nwrote %s\n", s.particles_size(),
              s.bonds_size(), s.walls_size(), s.materials_size(),
              imported->spec.scenario().has_compaction() ? "compaction" : "dynamic run",
              a.out.c_str());
  return kOk;
}

int RateCheck(const Args& a) {
  if (a.positional.size() != 1) return Usage("rate-check needs exactly one spec (or scene) file");
  absl::StatusOr<v1::SimulationSpec> spec = LoadInputs(a);
  if (!spec.ok()) return Fail(spec.status(), kBadInput);
  RateCheckOptions opt;
  opt.prefix_fraction = a.prefix_fraction;
  opt.max_r2_loss = a.max_r2_loss;
  opt.threads = a.threads;
  opt.factors.clear();
  for (absl::string_view f : absl::StrSplit(a.factors.empty() ? "1,10,100" : a.factors, ',')) {
    double x;
    if (!absl::SimpleAtod(f, &x) || !(x > 0)) return Usage("--factors: each factor must be > 0");
    opt.factors.push_back(x);
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  opt.cancelled = [] { return g_interrupted != 0; };
  absl::StatusOr<RateCheckReport> report = RunRateCheck(*spec, opt);
  if (!report.ok()) {
    const absl::StatusCode code = report.status().code();
    if (code == absl::StatusCode::kCancelled) return Fail(report.status(), kCancelled);
    const bool bad =
        code == absl::StatusCode::kInvalidArgument || code == absl::StatusCode::kFailedPrecondition;
    return Fail(report.status(), bad ? kBadInput : kRunFailed);
  }
  std::fputs(FormatRateCheck(*report).c_str(), stdout);
  return kOk;
}

int Plot(const Args& a) {
  if (a.positional.size() != 1) return Usage("plot needs exactly one output folder");
  std::string error;
  const int code = RunPlotTool(a.positional[0], a.out, &error);
  if (code < 0) return Fail(absl::FailedPreconditionError(error), kInternal);
  return code;
}

int Bed(const Args& a) {
  if (a.positional.empty()) return Usage("bed needs prepare or compact");
  const std::string sub = a.positional[0];
  Args rest = a;
  rest.positional.erase(rest.positional.begin());
  if (sub == "compact") {
    if (a.bed.empty()) return Usage("bed compact needs --bed FILE");
    return Run(rest);
  }
  if (sub != "prepare") return Usage("bed: unknown subcommand " + sub + " (prepare, compact)");
  if (rest.positional.size() != 1) return Usage("bed prepare needs exactly one BED.json");
  if (a.out.empty()) return Usage("bed prepare needs --out DIR");
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  ProgressPrinter progress(stderr, ProgressPrinter::ModeFor(stderr, a.quiet));
  RunOptions options;
  options.threads = a.threads;
  if (absl::Status st = SelectBackend(a, &options); !st.ok()) return Fail(st, kUsage);
  options.on_progress = [&](const RunProgress& p) { progress.Report(p); };
  options.cancelled = [] { return g_interrupted != 0; };
  std::string error;
  const int code = PrepareBedCommand(rest.positional[0], a.out, a.overwrite, options, &error);
  progress.Finish();
  if (code != 0) return Fail(absl::UnknownError(error), code);
  return kOk;
}

int Main(int argc, char** argv) {
  for (int k = 1; k < argc; ++k) {
    if (!std::strcmp(argv[k], "--help") || !std::strcmp(argv[k], "-h") ||
        (k == 1 && !std::strcmp(argv[k], "help"))) {
      std::fputs(kUsageText, stdout);
      return kOk;
    }
    if (!std::strcmp(argv[k], "--version")) {
      std::printf("bpmcal-sim %s\n", CodeVersion());
      return kOk;
    }
  }
  Args args;
  if (std::string error = Parse(argc, argv, args); !error.empty()) return Usage(error);
  if (args.command == "generate") return Generate(args);
  if (args.command == "run") return Run(args);
  if (args.command == "validate") return Validate(args);
  if (args.command == "import") return Import(args);
  if (args.command == "rate-check") return RateCheck(args);
  if (args.command == "plot") return Plot(args);
  if (args.command == "bed") return Bed(args);
  if (args.command.empty())
    return Usage("missing command (generate, run, validate, import, rate-check, plot)");
  return Usage("unknown command " + args.command);
}

}  // namespace
}  // namespace bpmcal

int main(int argc, char** argv) {
  try {
    return bpmcal::Main(argc, argv);
  } catch (const std::exception& e) {  // nothing should throw; report instead of aborting
    std::fprintf(stderr, "bpmcal-sim: internal error: %s\n", e.what());
    return 1;
  }
}
