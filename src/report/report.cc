#include "cleggtune/report/report.h"

#include "cleggtune/common/cancellation.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <sstream>
#include <stdexcept>

#include "cleggtune/common/atomic_file.h"
#include "cleggtune/common/document.h"
#include "cleggtune/common/gnuplot.h"
#include "cleggtune/common/number_format.h"
#include "cleggtune/common/thread_pool.h"
#include "cleggtune/report/reproduce_config.h"
#include "cleggtune/report/tables.h"

namespace cleggtune {
namespace {

std::string F(double v, int digits = 5) { return Significant(v, digits, "n/a"); }
std::string Pct(double v) { return Fixed(v, 2, "n/a"); }

// The report's figures as document figures: figures/<id>.png, linked SVG.
DocumentFigure AsDocumentFigure(const ReportFigure& f) {
  return {f.id, f.caption, "figures/" + f.id + ".png", "figures/" + f.id + ".svg"};
}

std::string Now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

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

// The sweep of both controllers as a table: one row per (platform, value).
void SweepTable(Document& doc, const Reproduction& rep, const Sweep& sweep,
                const std::function<std::string(double)>& label) {
  const std::size_t np = rep.options.platforms.size();
  const std::size_t nv = np == 0 ? 0 : sweep.points.size() / (np * 2);
  std::vector<std::vector<std::string>> rows = {
      {"platform", sweep.parameter, "IAE SMC", "IAE SMC+Clegg", "TVu SMC", "TVu SMC+Clegg", "TVu_D SMC",
       "TVu_D SMC+Clegg", "max error SMC", "max error SMC+Clegg", "SMC+Clegg lower IAE / TVu"}};
  for (std::size_t p = 0; p < np; ++p)
    for (std::size_t v = 0; v < nv; ++v) {
      const SweepPoint& a = sweep.points[(p * 2) * nv + v];
      const SweepPoint& b = sweep.points[(p * 2 + 1) * nv + v];
      auto cell = [](const SweepPoint& pt, double value) {
        return pt.run.status == RunStatus::kOk ? F(value)
                                               : "diverged at " + F(pt.run.stop_time, 4) + " s";
      };
      const bool ok = a.run.status == RunStatus::kOk && b.run.status == RunStatus::kOk;
      std::string lower = ok ? std::string(b.run.metrics.IAE < a.run.metrics.IAE ? "yes" : "no") + " / " +
                                   (b.run.metrics.TVu < a.run.metrics.TVu ? "yes" : "no")
                             : "n/a";
      rows.push_back({a.run.platform, label(a.value), cell(a, a.run.metrics.IAE), cell(b, b.run.metrics.IAE),
                      cell(a, a.run.metrics.TVu), cell(b, b.run.metrics.TVu), cell(a, a.run.metrics.TVu_D),
                      cell(b, b.run.metrics.TVu_D), F(a.run.metrics.max_error, 4),
                      F(b.run.metrics.max_error, 4), lower});
    }
  doc.Table(rows);
}

// Where along a sweep SMC+Clegg has the lower IAE and the lower TVu, per platform.
std::string SweepFinding(const Reproduction& rep, const Sweep& sweep, const std::string& what,
                         const std::function<std::string(double)>& label) {
  const std::size_t np = rep.options.platforms.size();
  const std::size_t nv = np == 0 ? 0 : sweep.points.size() / (np * 2);
  std::string out = "**" + what + "** (" + sweep.parameter + "): " + rep.smc_clegg.name + " has the lower ";
  for (int metric = 0; metric < 2; ++metric) {
    out += metric == 0 ? "IAE at " : "; the lower TVu at ";
    for (std::size_t p = 0; p < np; ++p) {
      std::string values;
      for (std::size_t v = 0; v < nv; ++v) {
        const SweepPoint& a = sweep.points[(p * 2) * nv + v];
        const SweepPoint& b = sweep.points[(p * 2 + 1) * nv + v];
        if (a.run.status != RunStatus::kOk || b.run.status != RunStatus::kOk) continue;
        const bool lower = metric == 0 ? b.run.metrics.IAE < a.run.metrics.IAE : b.run.metrics.TVu < a.run.metrics.TVu;
        if (lower) values += (values.empty() ? "" : ", ") + label(a.value);
      }
      out += std::string(p ? "; " : "") + "`" + ToString(rep.options.platforms[p]) + "` " +
             (values.empty() ? "none" : values);
    }
  }
  std::string all;
  for (std::size_t v = 0; v < nv; ++v) all += (all.empty() ? "" : ", ") + label(sweep.points[v].value);
  return out + " (of " + all + ").";
}

Document BuildDoc(const Reproduction& rep, const std::vector<ReportFigure>& figs, const ReportOptions& opt) {
  Document doc;
  const StudyConfig& st = rep.study;
  const std::size_t np = rep.options.platforms.size();
  const ReproduceOptions& o = rep.options;
  const std::string smc = rep.smc.name, clegg = rep.smc_clegg.name;

  doc.Heading(1, "Reproduction: SMC vs SMC+Clegg on the mobile manipulator (study `" + st.scenario.name + "`)");
  doc.Paragraph("Generated by `" + (opt.command.empty() ? std::string("cleggtune reproduce") : opt.command) + "` on " +
        Now() + " from `" + (st.path.empty() ? std::string("(text)") : st.path) + "`. Paper: *A New Sliding " +
        "Mode Control Proposal with a Clegg Integrator for a Mobile Manipulator*. Gains: " + smc + " lambda1 = " +
        F(rep.smc.lambda1) + ", kD = " + F(rep.smc.k_d) + ", delta = " + F(rep.smc.delta) + "; " + clegg +
        " lambda1 = " + F(rep.smc_clegg.lambda1) + ", kD = " + F(rep.smc_clegg.k_d) + ", delta = " +
        F(rep.smc_clegg.delta) + ", K_Cl = " + F(rep.smc_clegg.k_cl) + ", W = " +
        std::to_string(rep.smc_clegg.reset_filter_window) + ". Every run integrates the plant with " +
        IntegratorText(rep.integrator) + (o.integrator ? " (`reproduce.integrator`; the study file says " +
                                                             IntegratorText(st.scenario.simulation.integrator) + ")"
                                                       : "") +
        "; " + std::to_string(rep.runs) + " closed-loop runs on " + std::to_string(rep.threads) +
        " threads took " + F(rep.wall_ms / 1000.0, 3) + " s.");

  // ---- findings ----
  doc.Heading(2, "Findings");
  std::vector<std::string> findings;
  for (std::size_t p = 0; p < np; ++p) {
    const Table1Row& a = rep.table1[p * 2];
    const Table1Row& b = rep.table1[p * 2 + 1];
    std::string holds, fails;
    for (std::size_t m = 0; m < 4; ++m) {
      const Claim& c = rep.claims[p * 4 + m];
      std::string item = c.metric + " " + Pct(c.delta_percent) + " %";
      (c.holds ? holds : fails) += (c.holds ? (holds.empty() ? "" : ", ") : (fails.empty() ? "" : ", ")) + item;
    }
    std::string s = "**" + a.run.platform + "**: ";
    const StabilityRow& stab = rep.stability[p * 3];
    if (a.run.status != RunStatus::kOk || b.run.status != RunStatus::kOk) {
      s += "a run diverged (" + a.run.message + b.run.message + "). ";
    } else if (!a.evidence.tracks || !b.evidence.tracks) {
      s += "the study's gains do not settle: max ||e|| " + F(a.run.metrics.max_error, 3) + " m (" + smc + ") and " +
           F(b.run.metrics.max_error, 3) + " m (" + clegg + "), still " + F(a.evidence.tail_max_error, 3) + " / " +
           F(b.evidence.tail_max_error, 3) + " m in the last " + F(o.tail_window, 3) + " s, oscillating at " +
           F(a.evidence.dominant_hz, 3) + " / " + F(b.evidence.dominant_hz, 3) + " Hz; the linearised loop at rest is " +
           ToString(stab.result.verdict) + " with |z| = " + F(stab.result.radius_excluding_neutral, 5) + " at " +
           F(stab.result.dominant.frequency_hz, 3) + " Hz. ";
    } else {
      s += "both controllers track (max ||e|| " + F(a.run.metrics.max_error, 3) + " / " +
           F(b.run.metrics.max_error, 3) + " m; linearised |z| = " + F(stab.result.radius_excluding_neutral, 5) +
           " apart from the neutral z = 1). ";
    }
    s += "Claims that hold (reduction by " + clegg + "): " + (holds.empty() ? "none" : holds) +
         "; that do not: " + (fails.empty() ? "none" : fails) + ".";
    findings.push_back(s);
  }
  findings.push_back("The paper's absolute numbers (IAE " + F(PaperTable1()[0].smc) + " / " +
                     F(PaperTable1()[0].smc_clegg) + ") are matched by no variant: the paper does not state "
                     "its scenario fully (SPEC §4).");
  if (rep.integrator_check.ran) {
    double worst = 0;
    for (const IntegratorCheckRow& r : rep.integrator_check.rows) worst = std::max(worst, r.max_rel_diff);
    findings.push_back("Integrator dependence: Table 1 with the study's " +
                       IntegratorText(rep.integrator_check.study) + " differs by at most " + F(100 * worst, 3) +
                       " % (relative) and changes " + std::to_string(rep.integrator_check.claims_changed) +
                       " claim verdict(s).");
  }
  auto plain_label = [](double v) { return F(v); };
  findings.push_back(SweepFinding(rep, rep.sample_time, "Sample time", plain_label));
  findings.push_back(SweepFinding(rep, rep.noise, "Measurement noise", plain_label));
  findings.push_back(SweepFinding(rep, rep.saturation, "Input saturation",
                                  [](double v) { return v > 0 ? F(v) : std::string("none"); }));
  {
    std::string k = "**K_Cl sweep**: the K_Cl with the lowest IAE ";
    const std::size_t nv = np == 0 ? 0 : rep.k_cl.points.size() / np;
    for (std::size_t p = 0; p < np; ++p) {
      std::size_t best = 0;
      for (std::size_t v = 0; v < nv; ++v) {
        const SweepPoint& pt = rep.k_cl.points[p * nv + v];
        if (pt.run.status == RunStatus::kOk && pt.run.metrics.IAE < rep.k_cl.points[p * nv + best].run.metrics.IAE) best = v;
      }
      if (nv == 0) break;
      const SweepPoint& pt = rep.k_cl.points[p * nv + best];
      k += std::string(p ? "; " : "") + "`" + ToString(o.platforms[p]) + "` " + F(pt.value) + " (IAE " +
           F(pt.run.metrics.IAE, 4) + " against " + F(rep.table1[p * 2].run.metrics.IAE, 4) + " for SMC)";
    }
    findings.push_back(k + ".");
  }
  for (const MonteCarloResult& mc : rep.monte_carlo) {
    findings.push_back("Monte-Carlo over B (+-" + F(100 * o.monte_carlo.band, 3) + " %, " +
                       std::to_string(mc.draws.size()) + " draws, `" + mc.platform + "`): " + clegg +
                       " has the lower IAE in " + F(100 * mc.share_clegg_better_IAE, 3) + " % and the lower TVu in " +
                       F(100 * mc.share_clegg_better_TVu, 3) + " % of the draws.");
  }
  doc.List(findings);

  // ---- Table 1 ----
  doc.Heading(2, "Table 1 side by side");
  doc.Paragraph("SMC and SMC+Clegg with the study's gains on the three `plant.platform` variants (SPEC §1), next to the "
        "paper's Table 1 (SPEC §4). Δ % = 100 (SMC - SMC+Clegg) / SMC: positive is a reduction by SMC+Clegg.");
  {
    std::vector<std::string> header = {"metric", "paper SMC", "paper SMC+Clegg", "paper Δ %"};
    for (std::size_t p = 0; p < np; ++p) {
      const std::string pl = ToString(o.platforms[p]);
      header.push_back(pl + " SMC");
      header.push_back(pl + " SMC+Clegg");
      header.push_back(pl + " Δ %");
    }
    std::vector<std::vector<std::string>> rows = {header};
    const std::vector<std::string> metrics = {"IAE", "ISE", "TVu", "TVu_D", "max_error", "resets"};
    for (std::size_t m = 0; m < metrics.size(); ++m) {
      std::vector<std::string> row = {metrics[m]};
      if (m < 4) {
        row.push_back(F(PaperTable1()[m].smc));
        row.push_back(F(PaperTable1()[m].smc_clegg));
        row.push_back(Pct(PaperTable1()[m].delta_percent));
      } else {
        row.insert(row.end(), {"", "", ""});
      }
      for (std::size_t p = 0; p < np; ++p) {
        const Metrics& a = rep.table1[p * 2].run.metrics;
        const Metrics& b = rep.table1[p * 2 + 1].run.metrics;
        row.push_back(MetricText(a, metrics[m]));
        row.push_back(MetricText(b, metrics[m]));
        row.push_back(m < 4 ? Pct(rep.claims[p * 4 + m].delta_percent) : "");
      }
      rows.push_back(row);
    }
    std::vector<std::string> status = {"status", "", "", ""};
    for (std::size_t p = 0; p < np; ++p) {
      status.push_back(ToString(rep.table1[p * 2].run.status));
      status.push_back(ToString(rep.table1[p * 2 + 1].run.status));
      status.push_back("");
    }
    rows.push_back(status);
    doc.Table(rows);
  }
  doc.Heading(3, "The paper's claims per variant");
  doc.Paragraph("Claim: \"SMC+Clegg lowers this metric\" (the paper's Table 1 and text). Holds when both runs finish and "
        "SMC+Clegg's value is lower; the cell gives Δ %. A claim that holds between loops that do not settle is "
        "marked so.");
  {
    std::vector<std::vector<std::string>> rows;
    std::vector<std::string> header = {"claim", "paper"};
    for (std::size_t p = 0; p < np; ++p) header.push_back(ToString(o.platforms[p]));
    rows.push_back(header);
    for (std::size_t m = 0; m < 4; ++m) {
      std::vector<std::string> row = {"SMC+Clegg lowers " + rep.claims[m].metric,
                                      "holds (" + Pct(PaperTable1()[m].delta_percent) + " %)"};
      for (std::size_t p = 0; p < np; ++p) {
        const Claim& c = rep.claims[p * 4 + m];
        row.push_back(Verdict(c) + (c.both_track ? "" : ", loops do not settle"));
      }
      rows.push_back(row);
    }
    doc.Table(rows);
    std::vector<std::string> notes;
    for (std::size_t p = 0; p < np; ++p)
      if (!rep.claims[p * 4].note.empty()) notes.push_back("`" + rep.claims[p * 4].platform + "`: " + rep.claims[p * 4].note + ".");
    if (!notes.empty()) doc.List(notes);
  }
  doc.Heading(3, "Evidence per run");
  doc.Paragraph("Whether a run settles: the error over its last " + F(o.tail_window, 3) + " s (a run tracks when max ||e|| "
        "there stays below " + F(o.tracking_bound, 3) + " m), and the strongest frequency of e over that window (DFT).");
  {
    std::vector<std::vector<std::string>> rows = {{"platform", "controller", "status", "max ||e|| (m)",
                                                   "tail max ||e|| (m)", "tail rms ||e|| (m)", "strongest (Hz)",
                                                   "amplitude (m)", "resets", "settles"}};
    for (const Table1Row& r : rep.table1) {
      rows.push_back({r.run.platform, r.run.controller,
                      std::string(ToString(r.run.status)) + (r.run.message.empty() ? "" : ": " + r.run.message),
                      F(r.run.metrics.max_error, 4), F(r.evidence.tail_max_error, 4), F(r.evidence.tail_rms_error, 4),
                      // Below 10 um the "strongest frequency" is numerical dust.
                      r.evidence.dominant_amplitude < 1e-5 ? "-" : F(r.evidence.dominant_hz, 3),
                      F(r.evidence.dominant_amplitude, 3),
                      std::to_string(r.run.metrics.resets), r.evidence.tracks ? "yes" : "**no**"});
    }
    doc.Table(rows);
  }
  if (rep.integrator_check.ran) {
    doc.Heading(3, "Integrator check");
    doc.Paragraph("The same runs with the study file's own integrator, " + IntegratorText(rep.integrator_check.study) +
          ", against " + IntegratorText(rep.integrator_check.used) + " above. Claim verdicts changed: " +
          std::to_string(rep.integrator_check.claims_changed) + ".");
    std::vector<std::vector<std::string>> rows = {
        {"platform", "controller", "status", "IAE", "ISE", "TVu", "TVu_D", "resets", "max rel. diff"}};
    for (const IntegratorCheckRow& r : rep.integrator_check.rows)
      rows.push_back({r.platform, r.controller, ToString(r.status), F(r.metrics.IAE), F(r.metrics.ISE),
                      F(r.metrics.TVu), F(r.metrics.TVu_D), std::to_string(r.metrics.resets),
                      F(r.max_rel_diff, 3)});
    doc.Table(rows);
  }

  // ---- Figures 3-5 ----
  doc.Heading(2, "The paper's figures, redrawn");
  if (figs.empty()) doc.Paragraph("(No figures were drawn for this report.)");
  for (std::size_t p = 0; p < np; ++p) {
    const std::string pl = ToString(o.platforms[p]);
    if (!Find(figs, "fig3_" + pl)) continue;
    doc.Heading(3, "Platform `" + pl + "`");
    for (const char* stem : {"fig3_", "fig4_", "fig5_"})
      if (const ReportFigure* f = Find(figs, stem + pl)) doc.Figure(AsDocumentFigure(*f));
  }

  // ---- stability ----
  doc.Heading(2, "Local stability of the sampled loop");
  doc.Paragraph("The one-step map x_{k+1} = F(x_k) over Ts, x = [x, y, psi, u, omega, theta1..3, I_all (3), I_reset (3)], "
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
    for (std::size_t i = 0; i < rep.stability.size(); ++i) {
      const StabilityRow& row = rep.stability[i];
      const StabilityResult& r = row.result;
      const std::size_t p = i / 3;
      const Table1Row& sim = rep.table1[p * 2 + (i % 3 == 0 ? 0 : 1)];
      rows.push_back({row.platform, row.controller, ToString(r.mode), ToString(r.verdict), F(r.spectral_radius, 6),
                      F(r.radius_excluding_neutral, 6),
                      std::to_string(r.neutral_count) + " (" + std::to_string(r.neutral_plant_directions) + " + " +
                          std::to_string(r.neutral_integral_directions) + (r.neutral_semisimple ? "" : ", Jordan block") + ")",
                      r.dominant.Describe(),
                      sim.evidence.tracks ? "settles" : F(sim.evidence.dominant_hz, 3) + " Hz, " +
                                                            F(sim.evidence.dominant_amplitude, 3) + " m"});
    }
    doc.Table(rows);
  }
  {
    std::vector<std::vector<std::string>> rows = {{"platform", "mode", "delta", "K_Cl", "grid", "share with |z| < 1",
                                                   "study gains"}};
    for (const auto* list : {&rep.maps_flow, &rep.maps_reset})
      for (const StabilityMapRow& row : *list) {
        std::size_t stable = 0;
        for (double r : row.map.radius) stable += r < 1.0;
        const double share = row.map.radius.empty() ? 0 : static_cast<double>(stable) / row.map.radius.size();
        std::string at;
        for (const StabilityRow& s : rep.stability)
          if (s.platform == row.platform && s.result.mode == row.map.mode &&
              (row.map.mode == ResetMode::kResetEverySample || s.controller == smc))
            at = F(s.result.radius_excluding_neutral, 5);
        rows.push_back({row.platform, ToString(row.map.mode), F(row.map.delta), F(row.map.k_cl),
                        std::to_string(row.map.lambda1.size()) + " x " + std::to_string(row.map.k_d.size()) +
                            " (lambda1 " + F(row.map.lambda1.front()) + ".." + F(row.map.lambda1.back()) + ", kD " +
                            F(row.map.k_d.front()) + ".." + F(row.map.k_d.back()) + ")",
                        Pct(100 * share) + " %", "|z| = " + at});
      }
    doc.Table(rows);
  }
  if (const ReportFigure* f = Find(figs, "stability_map")) doc.Figure(AsDocumentFigure(*f));

  // ---- K_Cl sweep ----
  doc.Heading(2, "K_Cl sweep");
  doc.Paragraph(clegg + " with K_Cl from 0 to 1, every other gain fixed. K_Cl = 0 is SMC exactly (SPEC §2).");
  {
    std::vector<std::string> header = {"K_Cl"};
    for (std::size_t p = 0; p < np; ++p)
      for (const char* m : {"IAE", "TVu", "TVu_D", "resets"}) header.push_back(std::string(ToString(o.platforms[p])) + " " + m);
    std::vector<std::vector<std::string>> rows = {header};
    const std::size_t nv = np == 0 ? 0 : rep.k_cl.points.size() / np;
    for (std::size_t v = 0; v < nv; ++v) {
      std::vector<std::string> row = {F(rep.k_cl.points[v].value)};
      for (std::size_t p = 0; p < np; ++p) {
        const SweepPoint& pt = rep.k_cl.points[p * nv + v];
        if (pt.run.status != RunStatus::kOk) {
          row.insert(row.end(), {"diverged", "", "", ""});
          continue;
        }
        row.push_back(F(pt.run.metrics.IAE));
        row.push_back(F(pt.run.metrics.TVu));
        row.push_back(F(pt.run.metrics.TVu_D));
        row.push_back(std::to_string(pt.run.metrics.resets));
      }
      rows.push_back(row);
    }
    doc.Table(rows);
  }
  if (const ReportFigure* f = Find(figs, "k_cl_sweep")) doc.Figure(AsDocumentFigure(*f));

  auto plain = [](double v) { return F(v); };
  doc.Heading(2, "Sample-time sweep (discretisation)");
  doc.Paragraph("Both controllers with the study's gains at each Ts; the duration and the disturbance window stay in "
        "seconds, the filter window stays W samples (so its length in seconds scales with Ts).");
  SweepTable(doc, rep, rep.sample_time, plain);
  if (const ReportFigure* f = Find(figs, "sample_time_sweep")) doc.Figure(AsDocumentFigure(*f));

  doc.Heading(2, "Measurement noise");
  doc.Paragraph("Gaussian noise of the given standard deviation on each measured end-effector coordinate (seed " +
        std::to_string(st.scenario.noise.seed) + ", `noise.seed`); IAE is of the true error. Noise makes the "
        "filtered derivative change sign often, so the reset count grows with it (see resets in tables.json).");
  SweepTable(doc, rep, rep.noise, plain);
  if (const ReportFigure* f = Find(figs, "noise_sweep")) doc.Figure(AsDocumentFigure(*f));

  doc.Heading(2, "Input saturation");
  {
    std::string base;
    for (double b : o.saturation_base) base += (base.empty() ? "" : ", ") + F(b);
    doc.Paragraph("|U_i| <= level x base_i with base = [" + base + "] (u in m/s, omega and the joint rates in rad/s); "
          "'none' is the unsaturated loop.");
  }
  SweepTable(doc, rep, rep.saturation, [](double v) { return v > 0 ? F(v) : std::string("none"); });
  if (const ReportFigure* f = Find(figs, "saturation_sweep")) doc.Figure(AsDocumentFigure(*f));

  doc.Heading(2, "Monte-Carlo over plant mismatch");
  doc.Paragraph("Each B_i drawn uniformly in B_i (1 +- " + F(o.monte_carlo.band) + "), independently, " +
        std::to_string(o.monte_carlo.runs) + " draws per variant, seed " + std::to_string(o.monte_carlo.seed) +
        " (draw n has its own generator seeded from (seed, n), so the result does not depend on the thread "
        "count). The controllers do not use B; the plant does.");
  {
    std::vector<std::vector<std::string>> rows = {{"platform", "metric", "controller", "mean", "std", "min", "p5",
                                                   "median", "p95", "max", "ok runs"}};
    for (const MonteCarloResult& mc : rep.monte_carlo) {
      const std::pair<const char*, const Distribution*> d[] = {
          {"IAE", &mc.smc_IAE}, {"IAE", &mc.clegg_IAE}, {"TVu", &mc.smc_TVu}, {"TVu", &mc.clegg_TVu}};
      for (int k = 0; k < 4; ++k) {
        const Distribution& x = *d[k].second;
        rows.push_back({mc.platform, d[k].first, k % 2 == 0 ? smc : clegg, F(x.mean), F(x.std, 3), F(x.min), F(x.p05),
                        F(x.median), F(x.p95), F(x.max), std::to_string(x.count)});
      }
    }
    doc.Table(rows);
    std::vector<std::vector<std::string>> share = {
        {"platform", "SMC+Clegg lower IAE", "SMC+Clegg lower TVu", "both", "diverged (SMC / SMC+Clegg)"}};
    for (const MonteCarloResult& mc : rep.monte_carlo)
      share.push_back({mc.platform, Pct(100 * mc.share_clegg_better_IAE) + " %", Pct(100 * mc.share_clegg_better_TVu) + " %",
                       Pct(100 * mc.share_clegg_better_both) + " %",
                       std::to_string(mc.diverged_smc) + " / " + std::to_string(mc.diverged_clegg)});
    doc.Table(share);
  }
  if (!rep.b_invariance.empty()) {
    std::vector<std::string> items;
    for (const BInvariance& b : rep.b_invariance)
      items.push_back("`" + b.platform + "`: every B_i at (1 + " + F(o.monte_carlo.band) + ") changes Table 1 by at most " +
                      F(b.max_rel_diff, 3) + " (relative): " +
                      (b.platform == "kinematic" ? "this variant has no platform dynamics"
                                                 : "the inner velocity loop uses the plant's own B and cancels it exactly (SPEC §1)") +
                      ", so a Monte-Carlo over B says nothing here.");
    doc.List(items);
  }
  for (const MonteCarloResult& mc : rep.monte_carlo)
    if (const ReportFigure* f = Find(figs, "monte_carlo_" + mc.platform)) doc.Figure(AsDocumentFigure(*f));

  // ---- configuration ----
  doc.Heading(2, "Configuration, seeds and versions");
  doc.Paragraph("Measurement-noise seed " + std::to_string(st.scenario.noise.seed) + " (`noise.seed`), Monte-Carlo seed " +
        std::to_string(o.monte_carlo.seed) + " (`reproduce.monte_carlo.seed`). The resolved configuration "
        "(every default written out; `cleggtune reproduce` reads it back):");
  doc.Code(ResolvedConfigYaml(rep), "yaml");
  {
    std::vector<std::vector<std::string>> rows = {{"component", "version"}};
    for (const auto& [name, value] : Versions()) rows.push_back({name, value});
    rows.push_back({"threads", std::to_string(rep.threads)});
    doc.Table(rows);
  }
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
  run.Write("tables.json", ReproductionJson(rep));
  run.Write("config.yaml", "# Resolved by cleggtune reproduce; cleggtune reproduce reads it back.\n" +
                               ResolvedConfigYaml(rep));
  run.Write("report.md", ReportMarkdown(rep, drawn, options));
  run.Write("report.html", HtmlIn(rep, drawn, options, staged_root));
  ThrowIfCancelled();
  run.Commit();
  return files;
}

}  // namespace cleggtune
