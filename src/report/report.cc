#include "cleggtune/report/report.h"

#include "cleggtune/common/cancellation.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <functional>
#include <stdexcept>

#include "cleggtune/common/atomic_file.h"
#include "cleggtune/render/document.h"
#include "cleggtune/render/gnuplot.h"
#include "cleggtune/common/number_format.h"
#include "cleggtune/exec/thread_pool.h"
#include "cleggtune/report/reproduce_config.h"
#include "cleggtune/report/tables.h"

namespace cleggtune {
namespace {

std::string F(double v, int digits = 5) { return Significant(v, digits, "n/a"); }
std::string Pct(double v) { return Fixed(v, 2, "n/a"); }

// The report's figures as document figures: figures/<id>.svg, shown by the
// Markdown and embedded as text by the HTML. (The PNG beside it is a local
// preview, not committed: PNG is compressed already, so git stores it whole,
// and embedded as base64 it would be stored a second time in report.html.)
DocumentFigure AsDocumentFigure(const ReportFigure& f) {
  DocumentFigure d;
  d.id = f.id;
  d.caption = f.caption;
  d.svg = "figures/" + f.id + ".svg";
  return d;
}

}  // namespace

std::string UtcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

namespace {

std::string IntegratorText(const IntegratorOptions& o) {
  return std::string(ToString(o.method)) + " (rtol " + F(o.rtol, 3) + ", atol " + F(o.atol, 3) + ")";
}

std::string MetricText(const Metrics& m, const std::string& name) {
  double v = 0;
  MetricByName(m, name, &v);
  return F(v);
}

std::string Verdict(const Claim& c) {
  std::string s = c.holds ? "**holds**" : "does not hold";
  s += " (" + Pct(c.delta_percent) + " %)";
  return s;
}

const ReportFigure* Find(const std::vector<ReportFigure>& figs, const std::string& id) {
  for (const ReportFigure& f : figs)
    if (f.id == id) return &f;
  return nullptr;
}

using SweepOf = ControllerPair<Sweep> PlatformReproduction::*;

// The sweep of both controllers as a table: one row per (platform, value).
void SweepTable(Document& doc, const Reproduction& rep, SweepOf sweep,
                const std::function<std::string(double)>& label) {
  std::vector<std::vector<std::string>> rows = {
      {"platform", (rep.platforms.front().*sweep).smc.parameter, "IAE SMC", "IAE SMC+Clegg", "TVu SMC",
       "TVu SMC+Clegg", "TVu_D SMC", "TVu_D SMC+Clegg", "max error SMC", "max error SMC+Clegg",
       "SMC+Clegg lower IAE / TVu"}};
  auto cell = [](const SweepPoint& pt, double value) {
    return pt.run.status == RunStatus::kOk ? F(value) : "diverged at " + F(pt.run.stop_time, 4) + " s";
  };
  for (const PlatformReproduction& pl : rep.platforms) {
    const ControllerPair<Sweep>& both = pl.*sweep;
    for (std::size_t v = 0; v < both.smc.points.size(); ++v) {
      const SweepPoint& a = both.smc.points[v];
      const SweepPoint& b = both.smc_clegg.points[v];
      const bool ok = a.run.status == RunStatus::kOk && b.run.status == RunStatus::kOk;
      std::string lower = ok ? std::string(b.run.metrics[Metric::kIAE] < a.run.metrics[Metric::kIAE] ? "yes" : "no") + " / " +
                                   (b.run.metrics[Metric::kTVu] < a.run.metrics[Metric::kTVu] ? "yes" : "no")
                             : "n/a";
      rows.push_back({a.run.platform, label(a.value), cell(a, a.run.metrics[Metric::kIAE]), cell(b, b.run.metrics[Metric::kIAE]),
                      cell(a, a.run.metrics[Metric::kTVu]), cell(b, b.run.metrics[Metric::kTVu]), cell(a, a.run.metrics[Metric::kTVuD]),
                      cell(b, b.run.metrics[Metric::kTVuD]), F(a.run.metrics[Metric::kMaxError], 4),
                      F(b.run.metrics[Metric::kMaxError], 4), lower});
    }
  }
  doc.Table(rows);
}

// Where along a sweep SMC+Clegg has the lower IAE and the lower TVu, per platform.
std::string SweepFinding(const Reproduction& rep, SweepOf sweep, const std::string& what,
                         const std::function<std::string(double)>& label) {
  const Sweep& first = (rep.platforms.front().*sweep).smc;
  std::string out = "**" + what + "** (" + first.parameter + "): " + rep.smc_clegg.name + " has the lower ";
  for (int metric = 0; metric < 2; ++metric) {
    out += metric == 0 ? "IAE at " : "; the lower TVu at ";
    for (std::size_t p = 0; p < rep.platforms.size(); ++p) {
      const ControllerPair<Sweep>& both = rep.platforms[p].*sweep;
      std::string values;
      for (std::size_t v = 0; v < both.smc.points.size(); ++v) {
        const SweepPoint& a = both.smc.points[v];
        const SweepPoint& b = both.smc_clegg.points[v];
        if (a.run.status != RunStatus::kOk || b.run.status != RunStatus::kOk) continue;
        const bool lower =
            metric == 0 ? b.run.metrics[Metric::kIAE] < a.run.metrics[Metric::kIAE] : b.run.metrics[Metric::kTVu] < a.run.metrics[Metric::kTVu];
        if (lower) values += (values.empty() ? "" : ", ") + label(a.value);
      }
      out += std::string(p ? "; " : "") + "`" + ToString(rep.platforms[p].platform) + "` " +
             (values.empty() ? "none" : values);
    }
  }
  std::string all;
  for (const SweepPoint& pt : first.points) all += (all.empty() ? "" : ", ") + label(pt.value);
  return out + " (of " + all + ").";
}

std::string Plain(double v) { return F(v); }
// Saturation level 0 is the unsaturated loop.
std::string SaturationLabel(double v) { return v > 0 ? F(v) : std::string("none"); }

void FigureIfDrawn(Document& doc, const std::vector<ReportFigure>& figs, const std::string& id) {
  if (const ReportFigure* f = Find(figs, id)) doc.Figure(AsDocumentFigure(*f));
}

// ---- the sections, in the order of the report ----------------------------

void TitleSection(Document& doc, const Reproduction& rep, const ReportOptions& opt) {
  const StudyConfig& st = rep.study;
  const ReproduceOptions& o = rep.options;
  const std::string smc = rep.smc.name, clegg = rep.smc_clegg.name;
  doc.Heading(1, "Reproduction: SMC vs SMC+Clegg on the mobile manipulator (study `" + st.scenario.name + "`)");
  // No date, timing or host here: the report is committed and must not
  // change when an unchanged tree is run again (those go to run_info.json).
  doc.Paragraph(
      "Generated by `" + (opt.command.empty() ? std::string("cleggtune reproduce") : opt.command) + "` from `" +
      (st.path.empty() ? std::string("(text)") : st.path) + "`. Paper: *A New Sliding " +
      "Mode Control Proposal with a Clegg Integrator for a Mobile Manipulator*. Compared: " + smc + " and " + clegg +
      (rep.pair_reason.empty() ? std::string() : " (" + rep.pair_reason + ")") + ". Gains: " + smc + " lambda1 = " +
      F(rep.smc.lambda1) + ", kD = " + F(rep.smc.k_d) + ", delta = " + F(rep.smc.delta) + "; " + clegg +
      " lambda1 = " + F(rep.smc_clegg.lambda1) + ", kD = " + F(rep.smc_clegg.k_d) + ", delta = " +
      F(rep.smc_clegg.delta) + ", K_Cl = " + F(rep.smc_clegg.k_cl) + ", W = " +
      std::to_string(rep.smc_clegg.reset_filter_window) + ". Every run integrates the plant with " +
      IntegratorText(rep.integrator) +
      (o.integrator ? " (`reproduce.integrator`; the study file says " +
                          IntegratorText(st.scenario.simulation.integrator) + ")"
                    : "") +
      "; " + std::to_string(rep.runs) + " closed-loop runs (timings, threads and host: `run_info.json` beside "
      "this report, not committed).");
}

// One finding per variant: do the loops settle, and which claims hold.
std::string PlatformFinding(const Reproduction& rep, const PlatformReproduction& pl) {
  const Table1Row& a = pl.table1.smc;
  const Table1Row& b = pl.table1.smc_clegg;
  const ReproduceOptions& o = rep.options;
  const std::string smc = rep.smc.name, clegg = rep.smc_clegg.name;
  std::string holds, fails;
  for (const Claim& c : pl.claims) {
    std::string& list = c.holds ? holds : fails;
    list += (list.empty() ? "" : ", ") + c.metric + " " + Pct(c.delta_percent) + " %";
  }
  std::string s = "**" + a.run.platform + "**: ";
  const StabilityResult& stab = pl.stability.smc_flow.result;
  if (a.run.status != RunStatus::kOk || b.run.status != RunStatus::kOk) {
    s += "a run diverged (" + a.run.message + b.run.message + "). ";
  } else if (!a.evidence.tracks || !b.evidence.tracks) {
    s += "the study's gains do not settle: max ||e|| " + F(a.run.metrics[Metric::kMaxError], 3) + " m (" + smc + ") and " +
         F(b.run.metrics[Metric::kMaxError], 3) + " m (" + clegg + "), still " + F(a.evidence.tail_max_error, 3) + " / " +
         F(b.evidence.tail_max_error, 3) + " m in the last " + F(o.tail_window, 3) + " s, oscillating at " +
         F(a.evidence.dominant_hz, 3) + " / " + F(b.evidence.dominant_hz, 3) +
         " Hz; the linearised loop at rest is " + ToString(stab.verdict) + " with |z| = " +
         F(stab.radius_excluding_neutral, 5) + " at " + F(stab.dominant.frequency_hz, 3) + " Hz. ";
  } else {
    s += "both controllers track (max ||e|| " + F(a.run.metrics[Metric::kMaxError], 3) + " / " +
         F(b.run.metrics[Metric::kMaxError], 3) + " m; linearised |z| = " + F(stab.radius_excluding_neutral, 5) +
         " apart from the neutral z = 1). ";
  }
  return s + "Claims that hold (reduction by " + clegg + "): " + (holds.empty() ? "none" : holds) +
         "; that do not: " + (fails.empty() ? "none" : fails) + ".";
}

// The K_Cl with the lowest IAE per variant.
std::string KclFinding(const Reproduction& rep) {
  std::string k = "**K_Cl sweep**: the K_Cl with the lowest IAE ";
  for (std::size_t p = 0; p < rep.platforms.size(); ++p) {
    const PlatformReproduction& pl = rep.platforms[p];
    const std::vector<SweepPoint>& points = pl.k_cl.points;
    if (points.empty()) break;
    std::size_t best = 0;
    for (std::size_t v = 0; v < points.size(); ++v) {
      if (points[v].run.status == RunStatus::kOk && points[v].run.metrics[Metric::kIAE] < points[best].run.metrics[Metric::kIAE])
        best = v;
    }
    const SweepPoint& pt = points[best];
    k += std::string(p ? "; " : "") + "`" + ToString(pl.platform) + "` " + F(pt.value) + " (IAE " +
         F(pt.run.metrics[Metric::kIAE], 4) + " against " + F(pl.table1.smc.run.metrics[Metric::kIAE], 4) + " for SMC)";
  }
  return k + ".";
}

// The findings in one line: per variant, how many of the paper's claims
// hold and whether its loops settle.
std::string FindingsVerdict(const Reproduction& rep) {
  std::string s = "**Verdict**: " + rep.smc_clegg.name + " lowers ";
  for (std::size_t p = 0; p < rep.platforms.size(); ++p) {
    const PlatformReproduction& pl = rep.platforms[p];
    std::size_t holds = 0;
    for (const Claim& c : pl.claims) holds += c.holds ? 1 : 0;
    const bool settle = pl.table1.smc.run.status == RunStatus::kOk && pl.table1.smc_clegg.run.status == RunStatus::kOk &&
                        pl.table1.smc.evidence.tracks && pl.table1.smc_clegg.evidence.tracks;
    s += std::string(p ? "; " : "") + std::to_string(holds) + " of the paper's " + std::to_string(pl.claims.size()) +
         " metrics on `" + ToString(pl.platform) + "`" + (settle ? "" : " (loops that do not settle)");
  }
  return s + ".";
}

void FindingsSection(Document& doc, const Reproduction& rep) {
  const ReproduceOptions& o = rep.options;
  doc.Heading(2, "Findings");
  doc.Paragraph(FindingsVerdict(rep));
  std::vector<std::string> findings;
  for (const PlatformReproduction& pl : rep.platforms) findings.push_back(PlatformFinding(rep, pl));
  findings.push_back("The paper's absolute numbers (IAE " + F(PaperTable1()[0].smc) + " / " +
                     F(PaperTable1()[0].smc_clegg) + ") are matched by no variant: the paper does not state "
                     "its scenario fully.");
  if (rep.integrator_check.ran) {
    double worst = 0;
    for (const PlatformReproduction& pl : rep.platforms) {
      worst = std::max(worst, pl.integrator_check->smc.max_rel_diff);
      worst = std::max(worst, pl.integrator_check->smc_clegg.max_rel_diff);
    }
    findings.push_back("Integrator dependence: Table 1 with the study's " +
                       IntegratorText(rep.integrator_check.study) + " differs by at most " + F(100 * worst, 3) +
                       " % (relative) and changes " + std::to_string(rep.integrator_check.claims_changed) +
                       " claim verdict(s).");
  }
  findings.push_back(SweepFinding(rep, &PlatformReproduction::sample_time, "Sample time", Plain));
  findings.push_back(SweepFinding(rep, &PlatformReproduction::noise, "Measurement noise", Plain));
  findings.push_back(SweepFinding(rep, &PlatformReproduction::saturation, "Input saturation", SaturationLabel));
  findings.push_back(KclFinding(rep));
  for (const MonteCarloResult& mc : rep.monte_carlo) {
    findings.push_back("Monte-Carlo over B (+-" + F(100 * o.monte_carlo.band, 3) + " %, " +
                       std::to_string(mc.draws.size()) + " draws, `" + mc.platform + "`): " + rep.smc_clegg.name +
                       " has the lower IAE in " + F(100 * mc.share_clegg_better_IAE, 3) +
                       " % and the lower TVu in " + F(100 * mc.share_clegg_better_TVu, 3) + " % of the draws.");
  }
  doc.List(findings);
}

void Table1Section(Document& doc, const Reproduction& rep) {
  doc.Heading(2, "Table 1 side by side");
  doc.Paragraph("SMC and SMC+Clegg with the study's gains on the three `plant.platform` variants (docs/model.md), next "
                "to the paper's Table 1. Δ % = 100 (SMC - SMC+Clegg) / SMC: positive is a reduction by "
                "SMC+Clegg.");
  std::vector<std::string> header = {"metric", "paper SMC", "paper SMC+Clegg", "paper Δ %"};
  for (const PlatformReproduction& pl : rep.platforms) {
    const std::string name = ToString(pl.platform);
    header.push_back(name + " SMC");
    header.push_back(name + " SMC+Clegg");
    header.push_back(name + " Δ %");
  }
  std::vector<std::vector<std::string>> rows = {header};
  // The paper's Table 1 (its four claimed metrics first), not the whole catalogue.
  const std::vector<std::string> metrics = {"IAE", "ISE", "TVu", "TVu_D", "max_error", "resets"};
  for (std::size_t m = 0; m < metrics.size(); ++m) {
    const bool claimed = m < kClaimMetrics.size();  // the metrics of the paper's Table 1
    std::vector<std::string> row = {metrics[m]};
    if (claimed) {
      row.push_back(F(PaperTable1()[m].smc));
      row.push_back(F(PaperTable1()[m].smc_clegg));
      row.push_back(Pct(PaperTable1()[m].delta_percent));
    } else {
      row.insert(row.end(), {"", "", ""});
    }
    for (const PlatformReproduction& pl : rep.platforms) {
      row.push_back(MetricText(pl.table1.smc.run.metrics, metrics[m]));
      row.push_back(MetricText(pl.table1.smc_clegg.run.metrics, metrics[m]));
      row.push_back(claimed ? Pct(pl.claims[m].delta_percent) : "");
    }
    rows.push_back(row);
  }
  std::vector<std::string> status = {"status", "", "", ""};
  for (const PlatformReproduction& pl : rep.platforms) {
    status.push_back(ToString(pl.table1.smc.run.status));
    status.push_back(ToString(pl.table1.smc_clegg.run.status));
    status.push_back("");
  }
  rows.push_back(status);
  doc.Table(rows);
}

void ClaimsSection(Document& doc, const Reproduction& rep) {
  doc.Heading(3, "The paper's claims per variant");
  doc.Paragraph("Claim: \"SMC+Clegg lowers this metric\" (the paper's Table 1 and text). Holds when both runs "
                "finish and SMC+Clegg's value is lower; the cell gives Δ %. A claim that holds between loops "
                "that do not settle is marked so.");
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> header = {"claim", "paper"};
  for (const PlatformReproduction& pl : rep.platforms) header.push_back(ToString(pl.platform));
  rows.push_back(header);
  for (std::size_t m = 0; m < kClaimMetrics.size(); ++m) {
    std::vector<std::string> row = {std::string("SMC+Clegg lowers ") + kClaimMetrics[m],
                                    "holds (" + Pct(PaperTable1()[m].delta_percent) + " %)"};
    for (const PlatformReproduction& pl : rep.platforms) {
      const Claim& c = pl.claims[m];
      row.push_back(Verdict(c) + (c.both_track ? "" : ", loops do not settle"));
    }
    rows.push_back(row);
  }
  doc.Table(rows);
  // A note says why a variant's claims mean little; it is the same for each
  // of its claims, so the first one's is shown.
  std::vector<std::string> notes;
  for (const PlatformReproduction& pl : rep.platforms) {
    const Claim& first = pl.claims.front();
    if (!first.note.empty()) notes.push_back("`" + first.platform + "`: " + first.note + ".");
  }
  if (!notes.empty()) doc.List(notes);
}

void EvidenceSection(Document& doc, const Reproduction& rep) {
  const ReproduceOptions& o = rep.options;
  doc.Heading(3, "Evidence per run");
  doc.Paragraph("Whether a run settles: the error over its last " + F(o.tail_window, 3) +
                " s (a run tracks when max ||e|| there stays below " + F(o.tracking_bound, 3) +
                " m), and the strongest frequency of e over that window (DFT).");
  std::vector<std::vector<std::string>> rows = {{"platform", "controller", "status", "max ||e|| (m)",
                                                 "tail max ||e|| (m)", "tail rms ||e|| (m)", "strongest (Hz)",
                                                 "amplitude (m)", "resets", "settles"}};
  for (const PlatformReproduction& pl : rep.platforms)
    for (const Table1Row* r : {&pl.table1.smc, &pl.table1.smc_clegg}) {
      rows.push_back({r->run.platform, r->run.controller,
                      std::string(ToString(r->run.status)) + (r->run.message.empty() ? "" : ": " + r->run.message),
                      F(r->run.metrics[Metric::kMaxError], 4), F(r->evidence.tail_max_error, 4),
                      F(r->evidence.tail_rms_error, 4),
                      // Below 10 um the "strongest frequency" is numerical dust.
                      r->evidence.dominant_amplitude < 1e-5 ? "-" : F(r->evidence.dominant_hz, 3),
                      F(r->evidence.dominant_amplitude, 3), std::to_string(r->run.metrics.resets()),
                      r->evidence.tracks ? "yes" : "**no**"});
    }
  doc.Table(rows);
}

void IntegratorCheckSection(Document& doc, const Reproduction& rep) {
  const IntegratorCheck& check = rep.integrator_check;
  if (!check.ran) return;
  doc.Heading(3, "Integrator check");
  doc.Paragraph("The same runs with the study file's own integrator, " + IntegratorText(check.study) +
                ", against " + IntegratorText(check.used) + " above. Claim verdicts changed: " +
                std::to_string(check.claims_changed) + ".");
  std::vector<std::vector<std::string>> rows = {
      {"platform", "controller", "status", "IAE", "ISE", "TVu", "TVu_D", "resets", "max rel. diff"}};
  for (const PlatformReproduction& pl : rep.platforms)
    for (const IntegratorCheckRow* r : {&pl.integrator_check->smc, &pl.integrator_check->smc_clegg})
      rows.push_back({r->platform, r->controller, ToString(r->status), F(r->metrics[Metric::kIAE]), F(r->metrics[Metric::kISE]),
                      F(r->metrics[Metric::kTVu]), F(r->metrics[Metric::kTVuD]), std::to_string(r->metrics.resets()),
                      F(r->max_rel_diff, 3)});
  doc.Table(rows);
}

// Figs. 3-5 per variant.
void PaperFiguresSection(Document& doc, const Reproduction& rep, const std::vector<ReportFigure>& figs) {
  doc.Heading(2, "The paper's figures, redrawn");
  if (figs.empty()) doc.Paragraph("(No figures were drawn for this report.)");
  for (const PlatformReproduction& pl : rep.platforms) {
    const std::string name = ToString(pl.platform);
    if (!Find(figs, "fig3_" + name)) continue;
    doc.Heading(3, "Platform `" + name + "`");
    for (const char* stem : {"fig3_", "fig4_", "fig5_"}) FigureIfDrawn(doc, figs, stem + name);
  }
}

void StabilitySection(Document& doc, const Reproduction& rep, const std::vector<ReportFigure>& figs) {
  const ReproduceOptions& o = rep.options;
  doc.Heading(2, "Local stability of the sampled loop");
  doc.Paragraph(
      "The one-step map x_{k+1} = F(x_k) over Ts, x = [x, y, psi, u, omega, theta1..3, I_all (3), I_reset (3)], "
      "linearised by central differences (step " + F(o.stability.epsilon, 3) + " relative, one Richardson "
      "step) through the real loop step (controller law + " + IntegratorText(o.stability.integrator) +
      " over the interval) at rest at the initial configuration with the reference held still. The law sees "
      "its memory only through s = e + lambda1 ((1 - K_Cl) I_all + K_Cl I_reset); the reset decision (sign "
      "change of the moving-average-filtered error derivative) is discontinuous and is frozen: **flow** = no "
      "reset fires (both integrals integrate e), **reset every sample** = I_reset held at 0. The filter's own "
      "state (the last W derivatives) is a shift register that reaches U only through that decision: "
      "eigenvalues 0, left out. Eigenvalues at z = 1 (within " + F(o.stability.neutral_tolerance, 3) +
      ") are **neutral**: plant directions that keep e = 0 (the arm/base redundancy, 3 of them) and "
      "integrals the law does not use; when they are semisimple the loop is *marginal* there, not unstable. "
      "|z| excl. neutral < 1 means every other mode decays.");
  {
    std::vector<std::vector<std::string>> rows = {{"platform", "gain set", "mode", "verdict", "|z| max",
                                                   "|z| excl. neutral", "neutral (plant + integral)",
                                                   "dominant mode", "simulated oscillation"}};
    // Each gain set beside the simulated run of its controller.
    auto add = [&](const StabilityRow& row, const Table1Row& sim) {
      const StabilityResult& r = row.result;
      rows.push_back({row.platform, row.controller, ToString(r.mode), ToString(r.verdict),
                      F(r.spectral_radius, 6), F(r.radius_excluding_neutral, 6),
                      std::to_string(r.neutral_count) + " (" + std::to_string(r.neutral_plant_directions) +
                          " + " + std::to_string(r.neutral_integral_directions) +
                          (r.neutral_semisimple ? "" : ", Jordan block") + ")",
                      r.dominant.Describe(),
                      sim.evidence.tracks ? "settles"
                                          : F(sim.evidence.dominant_hz, 3) + " Hz, " +
                                                F(sim.evidence.dominant_amplitude, 3) + " m"});
    };
    for (const PlatformReproduction& pl : rep.platforms) {
      add(pl.stability.smc_flow, pl.table1.smc);
      add(pl.stability.smc_clegg_flow, pl.table1.smc_clegg);
      add(pl.stability.smc_clegg_reset, pl.table1.smc_clegg);
    }
    doc.Table(rows);
  }
  {
    std::vector<std::vector<std::string>> rows = {
        {"platform", "mode", "delta", "K_Cl", "grid", "share with |z| < 1", "study gains"}};
    // Each map with the study's own gains on it: the SMC gain set between
    // resets, the SMC+Clegg gain set reset at every sample.
    auto add = [&](const StabilityMapRow& row, const StabilityRow& study) {
      const StabilityMap& map = row.map;
      rows.push_back({row.platform, ToString(map.mode), F(map.delta), F(map.k_cl),
                      std::to_string(map.radius.rows()) + " x " + std::to_string(map.radius.cols()) +
                          " (lambda1 " + F(map.lambda1().front()) + ".." + F(map.lambda1().back()) + ", kD " +
                          F(map.k_d().front()) + ".." + F(map.k_d().back()) + ")",
                      Pct(100 * map.StableShare()) + " %",
                      "|z| = " + F(study.result.radius_excluding_neutral, 5)});
    };
    for (const PlatformReproduction& pl : rep.platforms) add(pl.map_flow, pl.stability.smc_flow);
    for (const PlatformReproduction& pl : rep.platforms) add(pl.map_reset, pl.stability.smc_clegg_reset);
    doc.Table(rows);
  }
  FigureIfDrawn(doc, figs, "stability_map");
}

std::string MarginMs(double seconds, bool beyond) { return (beyond ? ">= " : "") + F(1e3 * seconds, 3) + " ms"; }

std::string SimulatedMarginText(const SimulatedDelayMargin& m) {
  if (!m.tracks_without) return "none: " + m.lost;
  return MarginMs(m.margin, m.beyond_bracket);
}

std::string LinearisedMarginText(const std::optional<LinearisedDelayMargin>& m) {
  if (!m) return "n/a";
  if (!m->stable_without) return "none: |z| = " + F(m->radius_without, 5) + " without delay";
  return MarginMs(m->margin, m->beyond_bracket);
}

// Do reset elements cost latency tolerance? The pair's margins per platform.
void DelayMarginSection(Document& doc, const Reproduction& rep) {
  doc.Heading(2, "Delay margin (input latency)");
  const DelayMarginOptions o;
  doc.Paragraph(
      "How much input latency (plant.input_delay: the command of t_k acts from t_k + d) each controller "
      "tolerates beyond the plant's own. **Simulated**: bisection on full runs of the study over [0, " +
      F(1e3 * o.max_delay, 3) + " ms] to " + F(1e3 * o.tolerance, 3) + " ms; a run tracks when it ends ok with "
      "max_error <= " + F(o.max_error_bound, 3) + " m. **Linearised**: the one-step map above lifted with the "
      "commands in flight, the smallest extra delay at which |z| excl. neutral reaches 1 (scan in steps of " +
      F(o.scan_step, 2) + " Ts, then bisection), in flow and, for SMC+Clegg, reset every sample.");
  std::vector<std::vector<std::string>> rows = {
      {"platform", "controller", "simulated", "linearised (flow)", "linearised (reset every sample)"}};
  for (const PlatformReproduction& pl : rep.platforms) {
    for (const DelayMargin* m : {&pl.delay_margin.smc, &pl.delay_margin.smc_clegg}) {
      rows.push_back({ToString(pl.platform), m == &pl.delay_margin.smc ? rep.smc.name : rep.smc_clegg.name,
                      SimulatedMarginText(m->simulated), LinearisedMarginText(m->flow),
                      m->reset_every_sample ? LinearisedMarginText(m->reset_every_sample) : "-"});
    }
  }
  doc.Table(rows);
  // The answer, platform by platform, from the simulated reading.
  std::string answer;
  for (const PlatformReproduction& pl : rep.platforms) {
    const SimulatedDelayMargin& a = pl.delay_margin.smc.simulated;
    const SimulatedDelayMargin& b = pl.delay_margin.smc_clegg.simulated;
    answer += (answer.empty() ? "" : "; ") + std::string(ToString(pl.platform)) + ": ";
    if (!a.tracks_without || !b.tracks_without) {
      answer += "no simulated margin to compare (" +
                std::string(!a.tracks_without && !b.tracks_without ? "neither tracks"
                            : !a.tracks_without                    ? "SMC does not track"
                                                                   : "SMC+Clegg does not track") +
                " within the bound without extra delay)";
    } else if (std::abs(b.margin - a.margin) <= o.tolerance) {
      answer += "the same within " + F(1e3 * o.tolerance, 3) + " ms";
    } else {
      answer += "SMC+Clegg tolerates " + F(1e3 * std::abs(b.margin - a.margin), 3) + " ms " + (b.margin > a.margin ? "more" : "less");
    }
  }
  doc.Paragraph("Do the reset elements cost latency tolerance? " + answer + ".");
}

void KclSweepSection(Document& doc, const Reproduction& rep, const std::vector<ReportFigure>& figs) {
  doc.Heading(2, "K_Cl sweep");
  doc.Paragraph(rep.smc_clegg.name +
                " with K_Cl from 0 to 1, every other gain fixed. K_Cl = 0 is SMC exactly (tested).");
  std::vector<std::string> header = {"K_Cl"};
  for (const PlatformReproduction& pl : rep.platforms)
    for (const char* m : {"IAE", "TVu", "TVu_D", "resets"})
      header.push_back(std::string(ToString(pl.platform)) + " " + m);
  std::vector<std::vector<std::string>> rows = {header};
  const std::vector<SweepPoint>& values = rep.platforms.front().k_cl.points;  // the same K_Cl on each
  for (std::size_t v = 0; v < values.size(); ++v) {
    std::vector<std::string> row = {F(values[v].value)};
    for (const PlatformReproduction& pl : rep.platforms) {
      const SweepPoint& pt = pl.k_cl.points[v];
      if (pt.run.status != RunStatus::kOk) {
        row.insert(row.end(), {"diverged", "", "", ""});
        continue;
      }
      row.push_back(F(pt.run.metrics[Metric::kIAE]));
      row.push_back(F(pt.run.metrics[Metric::kTVu]));
      row.push_back(F(pt.run.metrics[Metric::kTVuD]));
      row.push_back(std::to_string(pt.run.metrics.resets()));
    }
    rows.push_back(row);
  }
  doc.Table(rows);
  FigureIfDrawn(doc, figs, "k_cl_sweep");
}

void SampleTimeSection(Document& doc, const Reproduction& rep, const std::vector<ReportFigure>& figs) {
  doc.Heading(2, "Sample-time sweep (discretisation)");
  doc.Paragraph("Both controllers with the study's gains at each Ts; the duration and the disturbance window stay "
                "in seconds, the filter window stays W samples (so its length in seconds scales with Ts).");
  SweepTable(doc, rep, &PlatformReproduction::sample_time, Plain);
  FigureIfDrawn(doc, figs, "sample_time_sweep");
}

void NoiseSection(Document& doc, const Reproduction& rep, const std::vector<ReportFigure>& figs) {
  doc.Heading(2, "Measurement noise");
  doc.Paragraph("Gaussian noise of the given standard deviation on each measured end-effector coordinate (seed " +
                std::to_string(rep.study.scenario.noise.seed) +
                ", `noise.seed`); IAE is of the true error. Noise makes the filtered derivative change sign "
                "often, so the reset count grows with it (see resets in tables.json).");
  SweepTable(doc, rep, &PlatformReproduction::noise, Plain);
  FigureIfDrawn(doc, figs, "noise_sweep");
}

void SaturationSection(Document& doc, const Reproduction& rep, const std::vector<ReportFigure>& figs) {
  doc.Heading(2, "Input saturation");
  std::string base;
  for (double b : rep.options.saturation_base) base += (base.empty() ? "" : ", ") + F(b);
  doc.Paragraph("|U_i| <= level x base_i with base = [" + base +
                "] (u in m/s, omega and the joint rates in rad/s); 'none' is the unsaturated loop.");
  SweepTable(doc, rep, &PlatformReproduction::saturation, SaturationLabel);
  FigureIfDrawn(doc, figs, "saturation_sweep");
}

void MonteCarloSection(Document& doc, const Reproduction& rep, const std::vector<ReportFigure>& figs) {
  const ReproduceOptions& o = rep.options;
  doc.Heading(2, "Monte-Carlo over plant mismatch");
  doc.Paragraph("Each B_i drawn uniformly in B_i (1 +- " + F(o.monte_carlo.band) + "), independently, " +
                std::to_string(o.monte_carlo.runs) + " draws per variant, seed " +
                std::to_string(o.monte_carlo.seed) +
                " (draw n has its own generator seeded from (seed, n), so the result does not depend on the "
                "thread count). The controllers do not use B; the plant does." +
                std::string(std::any_of(rep.monte_carlo.begin(), rep.monte_carlo.end(),
                                        [](const MonteCarloResult& mc) { return mc.platform == "compensated"; })
                                ? " On `compensated` the inner velocity loop keeps the nominal B (`plant.nominal_B`, "
                                  "default the scenario's B) while the plant's B is drawn, so it cancels eq. 9 only "
                                  "up to the mismatch."
                                : ""));
  std::vector<std::vector<std::string>> rows = {
      {"platform", "metric", "controller", "mean", "std", "min", "p5", "median", "p95", "max", "ok runs"}};
  for (const MonteCarloResult& mc : rep.monte_carlo) {
    const struct {
      const char* metric;
      const std::string& controller;
      const Distribution& d;
    } rows_of[] = {{"IAE", rep.smc.name, mc.smc_IAE},
                   {"IAE", rep.smc_clegg.name, mc.clegg_IAE},
                   {"TVu", rep.smc.name, mc.smc_TVu},
                   {"TVu", rep.smc_clegg.name, mc.clegg_TVu}};
    for (const auto& r : rows_of) {
      const Distribution& x = r.d;
      rows.push_back({mc.platform, r.metric, r.controller, F(x.mean), F(x.std, 3), F(x.min), F(x.p05),
                      F(x.median), F(x.p95), F(x.max), std::to_string(x.count)});
    }
  }
  doc.Table(rows);
  std::vector<std::vector<std::string>> share = {
      {"platform", "SMC+Clegg lower IAE", "SMC+Clegg lower TVu", "both", "diverged (SMC / SMC+Clegg)"}};
  for (const MonteCarloResult& mc : rep.monte_carlo)
    share.push_back({mc.platform, Pct(100 * mc.share_clegg_better_IAE) + " %",
                     Pct(100 * mc.share_clegg_better_TVu) + " %", Pct(100 * mc.share_clegg_better_both) + " %",
                     std::to_string(mc.diverged_smc) + " / " + std::to_string(mc.diverged_clegg)});
  doc.Table(share);
  if (!rep.b_invariance.empty()) {
    std::vector<std::string> items;
    for (const BInvariance& b : rep.b_invariance)
      items.push_back("`" + b.platform + "`: every B_i at (1 + " + F(o.monte_carlo.band) +
                      ") changes Table 1 by at most " + F(b.max_rel_diff, 3) + " (relative): " +
                      (b.platform == "kinematic"
                           ? "this variant has no platform dynamics"
                           : "the inner velocity loop uses the plant's own B and cancels it exactly") +
                      ", so a Monte-Carlo over B says nothing here.");
    doc.List(items);
  }
  for (const MonteCarloResult& mc : rep.monte_carlo) FigureIfDrawn(doc, figs, "monte_carlo_" + mc.platform);
}

// The paper's future work that other commands answer (the sweeps above
// answer the rest). Static text: the reset-family and tuning studies are
// separate `cleggtune tune` runs whose committed results it points to, from
// the default output directory results/<study>/.
void FutureWorkSection(Document& doc) {
  doc.Heading(2, "Future work of the paper, answered");
  doc.Paragraph("The paper leaves as future work a systematic tuning of K_Cl, other reset elements (first-order "
                "reset elements, partial reset), higher-order sliding modes, and the effects of noise, saturation, "
                "sampling and plant mismatch. The last four are the sweeps above; the others are studies of "
                "`cleggtune tune` in the repository:");
  doc.List({
      "Tuning instead of hand-picked gains: `studies/pareto_paper.yaml` gives Pareto fronts of IAE against TVu for "
      "SMC and SMC+Clegg with K_Cl searched in [0, 1] ([results/pareto_paper/report.md]"
      "(../pareto_paper/report.md)); the paper's gains are not on them (their max error exceeds 0.2 m on the "
      "dynamic platform).",
      "Other reset elements and super-twisting: `studies/reset_family.yaml` (dynamic platform), "
      "`reset_family_compensated.yaml` and `reset_family_wide.yaml` tune SMC, SMC+Clegg, SMC+FORE, partial-reset "
      "SMC, super-twisting (STA) and STA with a reset element side by side, compared by `cleggtune compare` "
      "([results/reset_family_comparison/report.md](../reset_family_comparison/report.md); the verdicts in "
      "[docs/reset_family.md](../../docs/reset_family.md)). Inside the default search box every reset element "
      "improves SMC's front, most at the low-IAE end; FORE and the partial reset add to the Clegg integrator only "
      "there; super-twisting is no better than SMC's boundary layer. With every range ten times wider the fronts "
      "of SMC, SMC+Clegg, SMC+FORE and STA coincide within 1 %: most of the advantage comes from the box.",
      "Plant mismatch as a design input: `studies/robust_paper.yaml` tunes over plant samples drawn from an "
      "identified covariance ([docs/robust_tuning.md](../../docs/robust_tuning.md)).",
  });
}

void ConfigurationSection(Document& doc, const Reproduction& rep) {
  doc.Heading(2, "Configuration, seeds and versions");
  doc.Paragraph("Measurement-noise seed " + std::to_string(rep.study.scenario.noise.seed) +
                " (`noise.seed`), Monte-Carlo seed " + std::to_string(rep.options.monte_carlo.seed) +
                " (`reproduce.monte_carlo.seed`). The resolved configuration (every default written out; "
                "`cleggtune reproduce` reads it back):");
  doc.Code(ResolvedConfigYaml(rep), "yaml");
  std::vector<std::vector<std::string>> rows = {{"component", "version"}};
  for (const auto& [name, value] : Versions()) rows.push_back({name, value});
  doc.Table(rows);
  doc.Paragraph("The run's wall time, thread count, date, command line and OS are in `run_info.json` (not "
                "committed: they change from run to run).");
}

Document BuildDoc(const Reproduction& rep, const std::vector<ReportFigure>& figs, const ReportOptions& opt) {
  Document doc;
  TitleSection(doc, rep, opt);
  FindingsSection(doc, rep);
  Table1Section(doc, rep);
  ClaimsSection(doc, rep);
  EvidenceSection(doc, rep);
  IntegratorCheckSection(doc, rep);
  PaperFiguresSection(doc, rep, figs);
  StabilitySection(doc, rep, figs);
  DelayMarginSection(doc, rep);
  KclSweepSection(doc, rep, figs);
  SampleTimeSection(doc, rep, figs);
  NoiseSection(doc, rep, figs);
  SaturationSection(doc, rep, figs);
  MonteCarloSection(doc, rep, figs);
  FutureWorkSection(doc);
  ConfigurationSection(doc, rep);
  return doc;
}

}  // namespace

std::string ResolvedConfigYaml(const Reproduction& rep) {
  return ToYaml(rep.study) + ToYaml(rep.options);
}

std::string ReportMarkdown(const Reproduction& rep, const std::vector<ReportFigure>& figures,
                           const ReportOptions& options) {
  return RenderMarkdown(BuildDoc(rep, figures, options));
}

namespace {

// The HTML with the figures' PNGs read from `dir`/figures/.
std::string HtmlIn(const Reproduction& rep, const std::vector<ReportFigure>& figures,
                   const ReportOptions& options, const std::string& dir) {
  return RenderHtml(BuildDoc(rep, figures, options), "cleggtune reproduction: " + rep.study.scenario.name, dir);
}

}  // namespace

std::string ReportHtml(const Reproduction& rep, const std::vector<ReportFigure>& figures,
                       const ReportOptions& options) {
  // Figures are read from their stems' PNGs.
  std::string dir = ".";
  if (!figures.empty()) {
    const std::string& stem = figures.front().figure.stem;  // <dir>/figures/<id>
    const std::size_t slash = stem.rfind("/figures/");
    if (slash != std::string::npos) dir = stem.substr(0, slash);
  }
  return HtmlIn(rep, figures, options, dir);
}

ReportFiles WriteReproduction(const Reproduction& rep, OutputDirectory& out, const ReportOptions& options) {
  const std::string& dir = out.path();
  ReportFiles files;
  files.dir = dir;
  // Everything is drawn and written into the staging area and appears in
  // `dir` together at Commit: an interrupted or failed reproduction leaves
  // the previous report whole.
  OutputDirectory::Transaction run = out.Begin();
  const std::string staged_root = run.StagedPath("");
  std::vector<ReportFigure> drawn;
  if (!options.figures) {
    files.figures_skipped = "figures disabled";
  } else if (!GnuplotAvailable()) {
    files.figures_skipped = "gnuplot not found on PATH";
  } else {
    run.StagedPath("figures/");
    std::vector<ReportFigure> figs = ReproductionFigures(rep, staged_root);
    ParallelFor(
        figs.size(), options.threads, [&](std::size_t i) { DrawFigure(figs[i].figure); },
        [&](std::size_t done) {
          if (options.figure_progress) options.figure_progress(done, figs.size());
        });
    for (const ReportFigure& f : figs) files.figures.push_back(dir + "/figures/" + f.id);
    drawn = std::move(figs);
  }
  files.tables = dir + "/tables.json";
  files.config = dir + "/config.yaml";
  files.markdown = dir + "/report.md";
  files.html = dir + "/report.html";
  files.run_info = dir + "/" + kRunInfoFile;
  run.Write("tables.json", ReproductionJson(rep, /*compact=*/false, /*indent=*/1, /*host_facts=*/false));
  run.Write(kRunInfoFile, RunInfoJson(rep, options.command, UtcNow()));
  run.Write("config.yaml", "# Resolved by cleggtune reproduce; cleggtune reproduce reads it back.\n" +
                               ResolvedConfigYaml(rep));
  run.Write("report.md", ReportMarkdown(rep, drawn, options));
  run.Write("report.html", HtmlIn(rep, drawn, options, staged_root));
  ThrowIfCancelled();
  run.Commit();
  return files;
}

}  // namespace cleggtune
