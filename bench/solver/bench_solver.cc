// Kernel benchmark: the paper's agglomerate (D 3.28 mm, r 152.5 µm, φ 0.555 -> ~690 particles,
// ~2656 bonds; Table 2 parameters) compacted at 3 mm/s with Δt = 5e-8 s, through the public
// RunSimulation. Prints steps/s, particle-steps/s and µs/step for 1 thread and all threads.
//
// Usage: bpmcal_bench_solver [steps (default 20000)] [piston start gap in m (default 0)]
// With gap 0 the piston starts touching the top particle, so contacts, bonds and walls are
// all active from the first step.
#include <omp.h>
#include <time.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <set>

#include "solver/scenario/run.h"

namespace {

bpmcal::v1::SimulationSpec PaperSpec(long steps, double gap) {
  bpmcal::v1::SimulationSpec spec;
  bpmcal::v1::Scene* s = spec.mutable_scene();
  bpmcal::v1::Material* m = s->add_materials();
  m->set_name("alginate aerogel");
  m->set_youngs_modulus_pa(5e6);
  m->set_poisson_ratio(0.2);
  m->set_density_kg_m3(90.0);
  bpmcal::v1::Material* steel = s->add_materials();
  steel->set_name("steel");
  steel->set_youngs_modulus_pa(2.1e11);
  steel->set_poisson_ratio(0.3);
  steel->set_density_kg_m3(7850.0);
  for (bpmcal::v1::ContactLaw* c : {s->mutable_particle_contact(), s->mutable_wall_contact()}) {
    c->set_restitution(0.5);
    c->set_sliding_friction(0.4);
    c->set_rolling_friction(0.2);
  }
  bpmcal::v1::BondLaw* b = s->mutable_bond_law();
  b->set_youngs_modulus_pa(4e6);
  b->set_poisson_ratio(0.2);
  b->set_yield_strain(0.0352);
  b->set_softening_ratio(-0.9);
  b->set_interlocking_ratio(30.0);
  s->set_bonded_contact(bpmcal::v1::BONDED_CONTACT_AFTER_YIELD);
  bpmcal::v1::AgglomerateSpec* a = s->mutable_agglomerate();
  a->set_diameter_m(3.28e-3);
  a->set_particle_radius_m(152.5e-6);
  a->set_solid_fraction(0.555);
  a->set_seed(1);
  bpmcal::v1::Scenario* sc = spec.mutable_scenario();
  sc->set_time_step_s(5e-8);
  sc->mutable_compaction()->set_piston_velocity_m_s(3e-3);
  sc->mutable_compaction()->set_initial_gap_m(gap > 0.0 ? gap : 1e-12);
  sc->mutable_compaction()->set_piston_material(1);
  sc->mutable_stop()->set_max_time_s(steps * 5e-8);
  sc->mutable_stop()->set_max_force_n(100.0);
  sc->mutable_outputs()->set_bond_stats_interval_s(steps * 5e-8 / 20.0);
  sc->mutable_outputs()->set_progress_interval_steps(1000);
  return spec;
}

double ProcessCpuSeconds() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

}  // namespace

int main(int argc, char** argv) {
  const long steps = argc > 1 ? std::atol(argv[1]) : 20000;
  const double gap = argc > 2 ? std::atof(argv[2]) : 0.0;
  const bpmcal::v1::SimulationSpec spec = PaperSpec(steps, gap);
  const int max_threads = omp_get_max_threads();
  std::printf("# paper agglomerate, %ld steps, dt 5e-8 s, piston 3 mm/s\n", steps);
  bool header = false;
  for (int threads : std::set<int>{1, max_threads}) {
    bpmcal::RunOptions opt;
    opt.threads = threads;
    opt.exact_threads = true;  // scaling is the question, not the size rule's choice
    // CPU time of the stepping phase only: between the first and the last progress callback
    // (every 1000 steps). On a loaded machine wall time includes waiting for a core; CPU time
    // per step (divided by the thread count) does not.
    double cpu_first = -1.0, cpu_last = 0.0;
    std::uint64_t step_first = 0, step_last = 0;
    opt.on_progress = [&](const bpmcal::RunProgress& p) {
      const double now = ProcessCpuSeconds();
      if (cpu_first < 0.0) cpu_first = now, step_first = p.steps;
      cpu_last = now;
      step_last = p.steps;
    };
    auto r = bpmcal::RunSimulation(spec, opt);
    if (!r.ok()) {
      std::fprintf(stderr, "run failed: %s\n", r.status().ToString().c_str());
      return 1;
    }
    const auto& f = r->facts();
    const double n = r->structure().particles();
    if (!header) {
      std::printf("# particles %u, bonds %u, rebuilds %u, final piston force %.4g N\n",
                  r->structure().particles(), r->structure().bonds(), f.neighbor_rebuilds(),
                  r->curve().empty() ? 0.0 : r->curve(r->curve_size() - 1).piston_force_n());
      std::printf(
          "| threads | steps/s | particle-steps/s | µs/step (wall) | CPU µs/step/thread |\n");
      std::printf("|---:|---:|---:|---:|---:|\n");
      header = true;
    }
    const double cpu_us = step_last > step_first
                              ? 1e6 * (cpu_last - cpu_first) / (step_last - step_first) / threads
                              : 0.0;
    std::printf("| %d | %.0f | %.3g | %.1f | %.1f |\n", threads, f.steps_per_s(),
                f.steps_per_s() * n, 1e6 / f.steps_per_s(), cpu_us);
  }
  return 0;
}
