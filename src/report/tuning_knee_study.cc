// knee.yaml: a study `cleggtune simulate` runs, the knee gains beside the
// configured ones.
#include "report/tuning_report_parts.h"

#include <set>
#include <sstream>

#include "cleggtune/study/study_config.h"

namespace cleggtune::tuning {
namespace tuning_report {

std::string KneeStudyYaml(const TuningStudyResult& r) {
  StudyConfig s = r.study.study;
  s.scenario.name = r.study.study.scenario.name + "_knee";
  s.controllers.clear();
  std::set<std::string> names;
  for (const ControllerTuning& c : r.controllers) {
    s.controllers.push_back(c.configured);
    names.insert(c.configured.name);
  }
  for (const ControllerTuning& c : r.controllers) {
    if (!c.knee) continue;
    ControllerConfig k = c.knee->controller;
    k.name = c.configured.name + " knee";
    while (names.count(k.name)) k.name += "'";
    names.insert(k.name);
    s.controllers.push_back(k);
  }
  std::ostringstream out;
  out << "# The knee gains of each tuned front next to the configured gains, on the\n"
      << "# study's scenario: cleggtune simulate " << r.out_dir << "/knee.yaml\n";
  return out.str() + ToYaml(s);
}

}  // namespace tuning_report
}  // namespace cleggtune::tuning
