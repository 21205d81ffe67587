#include "cleggtune/tuning/front_comparison.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "cleggtune/common/number_format.h"
#include "cleggtune/control/controller.h"
#include "cleggtune/metrics/metric_catalogue.h"
#include "cleggtune/render/gnuplot.h"
#include "cleggtune/tuning/tuning_study.h"

namespace cleggtune::tuning {
namespace {

std::vector<ObjectivePoint> Positive(const std::vector<ObjectivePoint>& points) {
  std::vector<ObjectivePoint> out;
  for (const ObjectivePoint& p : points)
    if (p[0] > 0 && p[1] > 0 && std::isfinite(p[0]) && std::isfinite(p[1])) out.push_back(p);
  return out;
}

// The non-dominated points of `points`, sorted by objective 1.
std::vector<ObjectivePoint> FrontOf(const std::vector<ObjectivePoint>& points) {
  std::vector<ObjectivePoint> out;
  for (std::size_t i : NonDominatedIndices(points)) out.push_back(points[i]);
  return out;
}

// Log-normalised coordinates of a front sorted by objective 1 (its ends are
// the extremes): u_i = (log f_i - log min f_i) / (log max f_i - log min f_i),
// 0 for a degenerate range.
std::vector<ObjectivePoint> LogNormalised(const std::vector<ObjectivePoint>& front) {
  std::vector<ObjectivePoint> u;
  if (front.empty()) return u;
  const double lo1 = std::log(front.front()[0]), hi1 = std::log(front.back()[0]);
  const double lo2 = std::log(front.back()[1]), hi2 = std::log(front.front()[1]);
  const auto scale = [](double v, double lo, double hi) { return hi > lo ? (std::log(v) - lo) / (hi - lo) : 0.0; };
  for (const ObjectivePoint& p : front) u.push_back({scale(p[0], lo1, hi1), scale(p[1], lo2, hi2)});
  return u;
}

double Position(const ObjectivePoint& u) { return 0.5 * (u[0] + 1.0 - u[1]); }

// One decimal below 10 %, none above; the choice is made on the rounded
// value, so 9.99999 % reads "10 %", as 10.00001 % does.
std::string Percent(double share) {
  std::ostringstream s;
  const double v = 100.0 * share;
  s << std::fixed << std::setprecision(std::abs(std::round(v * 10) / 10) < 10 ? 1 : 0) << v << " %";
  return s.str();
}

// Signed, one more decimal than Percent (hypervolume changes are small).
std::string Signed(double share) {
  std::ostringstream s;
  const double v = 100.0 * share;
  s << (v >= 0 ? "+" : "") << std::fixed << std::setprecision(std::abs(std::round(v * 100) / 100) < 10 ? 2 : 1) << v
    << " %";
  return s.str();
}

std::string Number(double v, int digits = 4) {
  std::ostringstream s;
  s << std::setprecision(digits) << v;
  return s.str();
}

// The sentence on one region of a pair: "at the knee B needs 12 % more IAE
// and TVu to match A".
std::string RegionSentence(const PairVerdict& v, const FrontComparison& c, FrontRegion region) {
  const RegionGap& g = v.local.regions[static_cast<int>(region)];
  const std::string& a = c.fronts[v.a].name;
  const std::string& b = c.fronts[v.b].name;
  const std::string where = "at the " + RegionName(region, c.objectives);
  const std::string both = c.objectives[0] + " and " + c.objectives[1];
  if (g.points == 0) return where + " the union front has no points (the log knee lies at that end)";
  if (std::abs(g.advantage) <= c.options.tie)
    return where + " they agree within " + Percent(c.options.tie) + " (" + a + " " + Number(g.gap_a, 4) + ", " + b +
           " " + Number(g.gap_b, 4) + ")";
  if (g.advantage > 0) return where + " " + b + " needs " + Percent(g.advantage) + " more " + both + " to match " + a;
  return where + " " + a + " needs " + Percent(g.gap_a / g.gap_b - 1.0) + " more " + both + " to match " + b;
}

}  // namespace

double MultiplicativeGap(const std::vector<ObjectivePoint>& front, const ObjectivePoint& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const ObjectivePoint& q : front) best = std::min(best, std::max(q[0] / p[0], q[1] / p[1]));
  return best;
}

LocalComparison CompareLocally(const std::vector<ObjectivePoint>& a_points, const std::vector<ObjectivePoint>& b_points,
                               const FrontComparisonOptions& options) {
  LocalComparison out;
  const std::vector<ObjectivePoint> a = FrontOf(Positive(a_points));
  const std::vector<ObjectivePoint> b = FrontOf(Positive(b_points));
  std::vector<ObjectivePoint> both = a;
  both.insert(both.end(), b.begin(), b.end());
  const std::vector<ObjectivePoint> u = FrontOf(both);
  out.union_points = u.size();
  if (u.empty() || a.empty() || b.empty()) return out;
  const std::vector<ObjectivePoint> ln = LogNormalised(u);
  // The knee in log coordinates: KneeIndex normalises by the ends itself.
  std::vector<ObjectivePoint> logs;
  for (const ObjectivePoint& p : u) logs.push_back({std::log(p[0]), std::log(p[1])});
  const std::size_t k = KneeIndex(logs);
  out.knee = u[k];
  out.knee_t = Position(ln[k]);
  std::array<double, kFrontRegions> sum_a{}, sum_b{};
  for (std::size_t i = 0; i < u.size(); ++i) {
    const double t = Position(ln[i]);
    const int r = t < out.knee_t - options.knee_half_width   ? 0
                  : t > out.knee_t + options.knee_half_width ? 2
                                                             : 1;
    ++out.regions[r].points;
    sum_a[r] += std::log(MultiplicativeGap(a, u[i]));
    sum_b[r] += std::log(MultiplicativeGap(b, u[i]));
  }
  for (int r = 0; r < kFrontRegions; ++r) {
    RegionGap& g = out.regions[r];
    if (g.points == 0) continue;
    g.gap_a = std::exp(sum_a[r] / static_cast<double>(g.points));
    g.gap_b = std::exp(sum_b[r] / static_cast<double>(g.points));
    g.advantage = g.gap_b / g.gap_a - 1.0;
  }
  return out;
}

std::vector<std::pair<std::size_t, std::size_t>> DefaultPairs(const std::vector<ComparedFront>& fronts) {
  const auto first_of = [&](const std::string& type) -> std::ptrdiff_t {
    for (std::size_t i = 0; i < fronts.size(); ++i)
      if (fronts[i].type == type) return static_cast<std::ptrdiff_t>(i);
    return -1;
  };
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  // Each front against the first front of each of its type's baselines
  // (ControllerTypeInfo::baselines), in the catalogue's order.
  for (std::size_t i = 0; i < fronts.size(); ++i) {
    const ControllerTypeInfo* type = FindControllerType(fronts[i].type);
    if (!type) continue;
    for (const std::string& baseline : type->baselines) {
      const std::ptrdiff_t b = first_of(baseline);
      if (b >= 0 && static_cast<std::size_t>(b) != i) pairs.emplace_back(i, static_cast<std::size_t>(b));
    }
  }
  return pairs;
}

FrontComparison CompareFronts(std::vector<ComparedFront> fronts,
                              const std::vector<std::pair<std::size_t, std::size_t>>& pairs,
                              const std::array<std::string, 2>& objectives, const FrontComparisonOptions& options) {
  FrontComparison c;
  c.objectives = objectives;
  c.options = options;
  c.fronts = std::move(fronts);
  std::vector<std::vector<ObjectivePoint>> points;
  for (const ComparedFront& f : c.fronts) points.push_back(f.points);
  c.hypervolume = CommonHypervolumes(points, &c.common);
  const std::size_t n = c.fronts.size();
  c.dominated_share.assign(n, std::vector<double>(n, 0.0));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j)
      if (i != j) c.dominated_share[i][j] = DominatedShare(points[i], points[j]);

  for (const auto& [a, b] : pairs) {
    if (a >= n || b >= n) throw std::invalid_argument("front pair index out of range");
    if (a == b) throw std::invalid_argument("a front is compared with itself: " + c.fronts[a].name);
    PairVerdict v;
    v.a = a;
    v.b = b;
    v.hypervolume_a = c.hypervolume[a];
    v.hypervolume_b = c.hypervolume[b];
    v.hypervolume_change = v.hypervolume_b > 0 ? (v.hypervolume_a - v.hypervolume_b) / v.hypervolume_b : 0.0;
    v.share_b_dominated_by_a = c.dominated_share[b][a];
    v.share_a_dominated_by_b = c.dominated_share[a][b];
    v.local = CompareLocally(points[a], points[b], options);
    const std::string& na = c.fronts[a].name;
    const std::string& nb = c.fronts[b].name;
    std::ostringstream text;
    if (v.local.union_points == 0 || Positive(points[a]).empty() || Positive(points[b]).empty()) {
      v.outcome = "not comparable";
      text << na << " vs " << nb << ": not comparable, "
           << (Positive(points[a]).empty() ? na : nb) << " has no feasible front.";
      v.text = text.str();
      c.pairs.push_back(std::move(v));
      continue;
    }
    bool favours_a = false, favours_b = false;
    for (const RegionGap& g : v.local.regions) {
      if (g.points == 0) continue;
      favours_a = favours_a || g.advantage > options.tie;
      favours_b = favours_b || g.advantage < -options.tie;
    }
    v.outcome = favours_a && favours_b ? "mixed" : favours_a ? "helps" : favours_b ? "hurts" : "no difference";
    const bool variant = IsResetType(c.fronts[a].type) && !IsResetType(c.fronts[b].type);
    text << "**" << na << " vs " << nb << "**: ";
    if (v.outcome == "helps") text << na << " is better" << (variant ? " (the reset element helps)" : "");
    else if (v.outcome == "hurts") text << na << " is worse" << (variant ? " (the reset element hurts)" : "");
    else if (v.outcome == "mixed") text << "mixed: each is better somewhere";
    else text << "no difference beyond " << Percent(options.tie);
    text << ". Common hypervolume " << Number(v.hypervolume_a, 5) << " vs " << Number(v.hypervolume_b, 5) << " ("
         << Signed(v.hypervolume_change) << "); " << Percent(v.share_b_dominated_by_a) << " of " << nb
         << "'s front is dominated by " << na << "'s, " << Percent(v.share_a_dominated_by_b) << " of " << na
         << "'s by " << nb << "'s. Where: ";
    for (int r = 0; r < kFrontRegions; ++r) {
      text << (r ? "; " : "") << RegionSentence(v, c, static_cast<FrontRegion>(r));
    }
    text << ".";
    v.text = text.str();
    c.pairs.push_back(std::move(v));
  }
  return c;
}

std::string RegionName(FrontRegion region, const std::array<std::string, 2>& objectives) {
  switch (region) {
    case FrontRegion::kLowObjective1End:
      return "low-" + objectives[0] + " end";
    case FrontRegion::kKnee:
      return "log knee";  // not tune's knee: in log coordinates (docs/tuning.md)
    case FrontRegion::kLowObjective2End:
      return "low-" + objectives[1] + " end";
  }
  return "";
}

std::string ComparisonMarkdown(const FrontComparison& c, const std::string& title) {
  const std::string o1 = c.objectives[0], o2 = c.objectives[1];
  std::ostringstream md;
  md << "## " << title << "\n\n";
  md << "### Fronts on one normalisation\n\n";
  md << "Normalisation of the union of all fronts: ideal (" << Number(c.common.normalisation.ideal[0], 6) << ", "
     << Number(c.common.normalisation.ideal[1], 6) << "), nadir (" << Number(c.common.normalisation.nadir[0], 6)
     << ", " << Number(c.common.normalisation.nadir[1], 6) << ") in " << o1 << " (" << MetricUnit(o1) << "), "
     << o2 << " (" << MetricUnit(o2) << "); reference point (1.1, 1.1) in normalised units.\n\n";
  double best = 0.0;
  for (double h : c.hypervolume) best = std::max(best, h);
  md << "| controller | type | front points | common hypervolume | vs the best |";
  for (const ComparedFront& f : c.fronts) md << " dominated by " << f.name << " |";
  md << "\n|---|---|---|---|---|";
  for (std::size_t j = 0; j < c.fronts.size(); ++j) md << "---|";
  md << "\n";
  for (std::size_t i = 0; i < c.fronts.size(); ++i) {
    const ComparedFront& f = c.fronts[i];
    md << "| " << f.name << " | " << f.type << " | " << f.points.size() << " | " << Number(c.hypervolume[i], 6)
       << " | " << (best > 0 ? Signed(c.hypervolume[i] / best - 1.0) : "-") << " |";
    for (std::size_t j = 0; j < c.fronts.size(); ++j)
      md << " " << (i == j ? std::string("-") : Percent(c.dominated_share[i][j])) << " |";
    md << "\n";
  }
  md << "\n*Dominated by X*: the share of the row's front points that some point of X's front dominates.\n\n";
  if (!c.pairs.empty()) {
    md << "### Verdicts\n\n";
    for (const PairVerdict& v : c.pairs) md << "- " << v.text << "\n";
    md << "\n| A vs B | outcome | HV change | ";
    for (int r = 0; r < kFrontRegions; ++r)
      md << RegionName(static_cast<FrontRegion>(r), c.objectives) << ": G_A / G_B (points) | ";
    md << "log knee of the union (" << o1 << ", " << o2 << ") |\n|---|---|---|---|---|---|---|\n";
    for (const PairVerdict& v : c.pairs) {
      md << "| " << c.fronts[v.a].name << " vs " << c.fronts[v.b].name << " | " << v.outcome << " | "
         << Signed(v.hypervolume_change) << " | ";
      for (const RegionGap& g : v.local.regions) {
        if (g.points == 0) md << "- (0) | ";
        else md << Number(g.gap_a, 4) << " / " << Number(g.gap_b, 4) << " (" << g.points << ") | ";
      }
      md << "(" << Number(v.local.knee[0], 4) << ", " << Number(v.local.knee[1], 4) << ") |\n";
    }
    md << "\nHow the verdicts are computed: for the two fronts A and B of a pair, U is the non-dominated union of "
          "both. For a point p of U, gap_F(p) = min over the points q of F of max(q_1 / p_1, q_2 / p_2) is the factor "
          "by which F must shrink in both objectives at once to reach p (1 when F attains p). U is cut into three "
          "regions along t = (u_1 + 1 - u_2) / 2, with u_i = log f_i normalised to [0, 1] over U: the log-knee region "
          "|t - t_knee| <= "
       << Number(c.options.knee_half_width, 3) << " around U's log knee (the point farthest below the chord in log "
       << "coordinates; not tune's and pick's knee, which is farthest below the chord in the front's linear units "
       << "normalised to [0, 1]), "
       << "the low-" << o1 << " end below it and the low-" << o2 << " end above it. G_F is the geometric mean of "
       << "gap_F over U's points in a region; \"B needs x % more\" means G_B / G_A = 1 + x. Differences within "
       << Percent(c.options.tie) << " count as none. A pair's outcome is *helps* when some region favours A beyond "
       << "that and none favours B, *hurts* the other way round, *mixed* when both happen.\n\n";
  }
  return md.str();
}

std::vector<std::size_t> DecimateFront(const std::vector<ObjectivePoint>& front, std::size_t max_points) {
  std::vector<std::size_t> all(front.size());
  for (std::size_t i = 0; i < front.size(); ++i) all[i] = i;
  if (front.size() <= max_points || max_points < 2) return all;
  // Arc length in log coordinates normalised by the front's ends.
  const std::vector<ObjectivePoint> u = LogNormalised(front);
  std::vector<double> s(front.size(), 0.0);
  for (std::size_t i = 1; i < front.size(); ++i) s[i] = s[i - 1] + std::hypot(u[i][0] - u[i - 1][0], u[i][1] - u[i - 1][1]);
  std::vector<std::size_t> out = {0};
  const double total = s.back();
  for (std::size_t k = 1; k + 1 < max_points; ++k) {
    const double target = total * static_cast<double>(k) / static_cast<double>(max_points - 1);
    const std::size_t i = static_cast<std::size_t>(std::lower_bound(s.begin(), s.end(), target) - s.begin());
    if (i > out.back() && i + 1 < front.size()) out.push_back(i);
  }
  out.push_back(front.size() - 1);
  return out;
}

// Tic marks 1, 2, 5 x 10^k within [lo, hi] for a log axis ("(0.01, 0.02, ...)"):
// gnuplot labels only the decades, which leaves a 3-to-60 axis with one label.
std::string LogTics(double lo, double hi) {
  std::string out;
  if (!(lo > 0) || !(hi > lo)) return "";
  for (int e = static_cast<int>(std::floor(std::log10(lo))); e <= static_cast<int>(std::ceil(std::log10(hi))); ++e) {
    for (double m : {1.0, 2.0, 5.0}) {
      const double v = m * std::pow(10.0, e);
      if (v >= lo && v <= hi) out += (out.empty() ? "(" : ", ") + ShortestRoundTrip(std::stod(Number(v, 3)));
    }
  }
  return out.empty() ? "" : out + ")";
}

std::vector<std::pair<double, double>> RelativeAttainment(const std::vector<ObjectivePoint>& front,
                                                          const std::vector<std::vector<ObjectivePoint>>& all,
                                                          std::size_t levels) {
  std::vector<ObjectivePoint> everything;
  for (const auto& f : all) everything.insert(everything.end(), f.begin(), f.end());
  const std::vector<ObjectivePoint> u = FrontOf(Positive(everything));
  const std::vector<ObjectivePoint> mine = FrontOf(Positive(front));
  std::vector<std::pair<double, double>> out;
  if (u.empty() || mine.empty() || levels < 2) return out;
  // g_F(x) = min f2 over F's points with f1 <= x: the front is sorted by f1
  // with f2 falling, so it is the f2 of the last point with f1 <= x.
  const auto attain = [](const std::vector<ObjectivePoint>& f, double x) {
    double best = std::numeric_limits<double>::infinity();
    for (const ObjectivePoint& p : f) {
      if (p[0] > x) break;
      best = p[1];
    }
    return best;
  };
  const double lo = std::log(u.front()[0]), hi = std::log(u.back()[0]);
  for (std::size_t k = 0; k < levels; ++k) {
    // The ends exactly (exp(log x) may fall just short of x).
    const double x = k == 0            ? u.front()[0]
                     : k + 1 == levels ? u.back()[0]
                                       : std::exp(lo + (hi - lo) * static_cast<double>(k) / static_cast<double>(levels - 1));
    const double gf = attain(mine, x), gu = attain(u, x);
    if (std::isfinite(gf) && std::isfinite(gu) && gu > 0) out.emplace_back(x, gf / gu);
  }
  return out;
}

Figure ComparisonFigure(const std::vector<FrontComparison>& comparisons, const std::vector<std::string>& titles,
                        const std::string& stem, std::size_t max_points) {
  static const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf",
                                   "#7f7f7f"};
  static const int kDash[] = {1, 1, 2, 1, 4, 2, 1, 4};
  Figure f;
  f.stem = stem;
  f.width = comparisons.size() > 1 ? 1500 : 850;
  f.height = 1050;
  std::ostringstream body;
  body << "set encoding utf8\n"
       << "set multiplot layout 2," << std::max<std::size_t>(1, comparisons.size())
       << " title 'Pareto fronts (top) and each front''s " << "objective 2 relative to the best front at equal objective 1 (bottom)' noenhanced\n";
  std::vector<std::string> top, bottom;
  for (std::size_t g = 0; g < comparisons.size(); ++g) {
    const FrontComparison& c = comparisons[g];
    std::vector<std::vector<ObjectivePoint>> all;
    for (const ComparedFront& cf : c.fronts) all.push_back(cf.points);
    double x_lo = std::numeric_limits<double>::infinity(), x_hi = 0, y_lo = x_lo, y_hi = 0, r_hi = 1.0;
    std::ostringstream plot, ratios;
    for (std::size_t i = 0; i < c.fronts.size(); ++i) {
      const std::vector<ObjectivePoint> front = FrontOf(Positive(c.fronts[i].points));
      std::ostringstream data, knee, rel;
      for (std::size_t k : DecimateFront(front, max_points))
        data << ShortestRoundTrip(front[k][0]) << " " << ShortestRoundTrip(front[k][1]) << "\n";
      for (const ObjectivePoint& p : front) {
        x_lo = std::min(x_lo, p[0]);
        x_hi = std::max(x_hi, p[0]);
        y_lo = std::min(y_lo, p[1]);
        y_hi = std::max(y_hi, p[1]);
      }
      if (!front.empty()) {
        std::vector<ObjectivePoint> logs;
        for (const ObjectivePoint& p : front) logs.push_back({std::log(p[0]), std::log(p[1])});
        const ObjectivePoint& kp = front[KneeIndex(logs)];
        knee << ShortestRoundTrip(kp[0]) << " " << ShortestRoundTrip(kp[1]) << "\n";
      }
      for (const auto& [x, r] : RelativeAttainment(front, all, max_points)) {
        rel << ShortestRoundTrip(x) << " " << ShortestRoundTrip(r) << "\n";
        r_hi = std::max(r_hi, r);
      }
      const std::string tag = std::to_string(g) + "_" + std::to_string(i);
      f.data.push_back({"front_" + tag + ".dat", front.empty() ? "nan nan\n" : data.str()});
      f.data.push_back({"knee_" + tag + ".dat", front.empty() ? "nan nan\n" : knee.str()});
      f.data.push_back({"rel_" + tag + ".dat", rel.str().empty() ? "nan nan\n" : rel.str()});
      const std::string lc = std::string(" lc rgb '") + kColours[i % 8] + "' dt " + std::to_string(kDash[i % 8]);
      const std::string title = " t '" + GnuplotEscape(c.fronts[i].name) + "' noenhanced";
      plot << (i ? ", " : "") << "datadir.'/front_" << tag << ".dat' u 1:2 w steps lw 1.8" << lc << title
           << ", datadir.'/knee_" << tag << ".dat' u 1:2 w p pt 7 ps 1.3 lc rgb '" << kColours[i % 8] << "' notitle";
      ratios << (i ? ", " : "") << "datadir.'/rel_" << tag << ".dat' u 1:2 w l lw 1.8" << lc << title;
    }
    if (!(x_hi > 0)) x_lo = 0.1, x_hi = 1, y_lo = 0.1, y_hi = 1;
    const std::string o1 = GnuplotEscape(c.objectives[0]) + " (" + MetricUnit(c.objectives[0]) + ")";
    const std::string o2 = GnuplotEscape(c.objectives[1]) + " (" + MetricUnit(c.objectives[1]) + ")";
    const std::string xrange = "[" + ShortestRoundTrip(x_lo / 1.15) + ":" + ShortestRoundTrip(x_hi * 1.15) + "]";
    const std::string xtics = LogTics(x_lo / 1.15, x_hi * 1.15), ytics = LogTics(y_lo / 1.15, y_hi * 1.15);
    std::ostringstream t;
    // The fronts fall from the top left: the key in the free top-right
    // corner, opaque over any curve that reaches it.
    t << "unset logscale\nset logscale xy\nset grid\nset key top right box opaque font ',9'\n"
      << (xtics.empty() ? "set xtics auto\n" : "set xtics " + xtics + "\n")
      << (ytics.empty() ? "set ytics auto\n" : "set ytics " + ytics + "\n")
      << "set xrange " << xrange << "\nset yrange [" << ShortestRoundTrip(y_lo / 1.15) << ":" << ShortestRoundTrip(y_hi * 1.15)
      << "]\nset xlabel '" << o1 << "' noenhanced\nset ylabel '" << o2 << "' noenhanced\n"
      << "set title '" << GnuplotEscape(g < titles.size() ? titles[g] : "") << ": fronts (dots: log knees)' noenhanced\n"
      << "plot " << plot.str() << "\n";
    top.push_back(t.str());
    std::ostringstream b;
    // The ratios fall to 1 towards the low-objective-2 end (right): the key
    // top right, over no curve.
    b << "unset logscale\nset logscale x\nset grid\nset key top right box opaque font ',9'\nset ytics auto\n"
      << "set xrange " << xrange << "\nset yrange [0.95:" << ShortestRoundTrip(std::min(r_hi * 1.05, 3.0)) << "]\n"
      << "set xlabel '" << o1 << "' noenhanced\nset ylabel '" << GnuplotEscape(c.objectives[1])
      << " / best " << GnuplotEscape(c.objectives[1]) << " at equal " << GnuplotEscape(c.objectives[0]) << "' noenhanced\n"
      << "set title '" << GnuplotEscape(g < titles.size() ? titles[g] : "") << ": 1 = on the best front' noenhanced\n"
      << "plot " << ratios.str() << "\n";
    bottom.push_back(b.str());
  }
  for (const std::string& t : top) body << t;
  for (const std::string& b : bottom) body << b;
  body << "unset multiplot\n";
  f.body = body.str();
  return f;
}

}  // namespace cleggtune::tuning
