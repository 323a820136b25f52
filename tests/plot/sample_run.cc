// Writes a small, hand-made output folder with the solver's own writers (curve.csv,
// bond_stats.csv), so the plot test follows the real file formats.
// usage: plot_sample_run DIR bed|single
//   curve: 41 points, displacement d_k = k * 10 um, piston force 1e5 N/m * d, bottom force half
//   of it; bed: strain = d / 1 mm, stress = F / 1e-4 m^2; single: strain and stress 0.
//   bond_stats: 6 samples, 4 bins over [-2e5, 2e5] Pa, intact 10 - k, removed k.
#include <cstdio>
#include <string>

#include "bpmcal/v1/result.pb.h"
#include "common/formats/result_writers.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: plot_sample_run DIR bed|single\n");
    return 2;
  }
  const std::string dir = argv[1];
  const bool bed = std::string(argv[2]) == "bed";
  bpmcal::v1::SimulationResult r;
  for (int k = 0; k <= 40; ++k) {
    bpmcal::v1::CurvePoint* p = r.add_curve();
    p->set_time_s(1e-4 * k);
    p->set_displacement_m(1e-5 * k);
    p->set_piston_force_n(1e5 * p->displacement_m());
    p->set_bottom_force_n(0.5 * p->piston_force_n());
    if (bed) {
      p->set_strain(p->displacement_m() / 1e-3);
      p->set_stress_pa(p->piston_force_n() / 1e-4);
    }
  }
  for (double e : {-2e5, -1e5, 0.0, 1e5, 2e5}) r.add_histogram_edges_pa(e);
  for (int k = 0; k < 6; ++k) {
    bpmcal::v1::BondStatsSample* s = r.add_bond_stats();
    s->set_time_s(8e-4 * k);
    s->set_displacement_m(8e-5 * k);
    s->set_intact(10 - k);
    s->set_removed(k);
    for (int b = 0; b < 4; ++b) s->add_stress_histogram(b == k % 4 ? 10 - k : 0);
  }
  absl::Status st = bpmcal::WriteCurveCsv(r, dir + "/curve.csv");
  if (st.ok()) st = bpmcal::WriteBondStatsCsv(r, dir + "/bond_stats.csv");
  if (!st.ok()) {
    std::fprintf(stderr, "%s\n", std::string(st.message()).c_str());
    return 1;
  }
  return 0;
}
