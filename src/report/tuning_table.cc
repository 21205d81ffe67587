// The summary table `cleggtune tune` prints (TuningTable).
#include "cleggtune/report/tuning_report.h"

#include <iomanip>
#include <sstream>

#include "cleggtune/common/number_format.h"
#include "cleggtune/control/effective_type.h"
#include "report/tuning_report_parts.h"

namespace cleggtune::tuning {
std::string TuningTable(const TuningStudyResult& r) {
  const auto& o = r.study.recipe.objectives;
  std::ostringstream out;
  out << std::left << std::setw(14) << "controller" << std::right << std::setw(8) << "evals" << std::setw(9)
      << "diverged" << std::setw(11) << "infeasible" << std::setw(8) << "front" << std::setw(9) << "bound"
      << std::setw(10) << "HV own" << std::setw(11) << "HV common" << std::setw(10) << "wall s"
      << "  status\n";
  for (const ControllerTuning& c : r.controllers) {
    long bound = 0;
    for (const TunedPoint& p : c.front) bound += p.on_bound.empty() ? 0 : 1;
    out << std::left << std::setw(14) << c.configured.name << std::right << std::setw(8) << c.search.archive.size()
        << std::setw(9) << c.search.not_completed << std::setw(11) << c.search.infeasible << std::setw(8)
        << c.front.size() << std::setw(9) << bound << std::setw(10) << Fixed(c.hypervolume.hypervolume, 4)
        << std::setw(11) << Fixed(c.common_hypervolume, 4) << std::setw(10) << Fixed(c.wall_ms / 1000.0, 1) << "  "
        << ToString(c.search.status) << "\n";
  }
  for (const ControllerTuning& c : r.controllers) {
    if (c.knee) {
      out << c.configured.name << " knee: " << tuning_report::GainsText(*c.knee, r.parameter_names, c.configured) << " -> " << o[0] << " " << Significant(c.knee->objectives[0], 4)
          << ", " << o[1] << " " << Significant(c.knee->objectives[1], 4) << "\n";
      // A knee whose gains make the type a simpler law in practice (a K_Cl of 1e-19): said, as pick says it.
      const SimulationOptions& sim = r.study.study.scenario.simulation;
      if (const std::string e = EffectiveControllerOf(c.knee->controller, sim.duration, sim.integrator.rtol)
                                    .Text(c.knee->controller);
          !e.empty())
        out << "  " << c.configured.name << " knee is " << e << "\n";
    }
    out << c.configured.name << " configured gains: " << ToString(c.configured_run.status) << ", " << "max_error "
        << Significant(c.configured_run.metrics[Metric::kMaxError], 4) << " m" << (c.configured_feasible ? "" : " (infeasible)") << "\n";
  }
  out << "common reference point (" << Significant(r.common.reference[0], 4) << ", " << Significant(r.common.reference[1], 4) << ") in ("
      << o[0] << ", " << o[1] << ")\n";
  return out.str();
}
}  // namespace cleggtune::tuning
