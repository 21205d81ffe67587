#include "cleggtune/tuning/study_time_left.h"

#include <algorithm>
#include <cmath>

namespace cleggtune::tuning {

StudyTimeLeft::StudyTimeLeft(const StudyShape& shape, double start_time)
    : shape_(shape), start_(start_time), now_(start_time) {}

void StudyTimeLeft::Close(Controller& c, double t) {
  switch (c.step) {
    case StudyStep::kSearch:
      c.search_seconds = t - c.search.start;
      break;
    case StudyStep::kComparison:
      c.comparison_seconds = t - c.comparison.start;
      break;
    case StudyStep::kSampling:
      c.sampling_seconds = t - c.sampling_start;
      break;
  }
}

void StudyTimeLeft::Update(double t, int index, StudyStep step, long queries, std::size_t front_size,
                           double model_seconds) {
  if (t < now_) return;
  now_ = t;
  if (index != index_) {
    if (current_) {
      Close(*current_, t);
      done_.push_back(*current_);
    }
    current_.emplace();
    // The first controller starts with the study; a later one when the
    // previous one's last step ended (its first line comes at its start).
    current_->start = done_.empty() ? start_ : t;
    current_->search.start = current_->start;
    current_->search.points.push_back({});
    index_ = index;
  }
  Controller& c = *current_;
  if (step != c.step && static_cast<int>(step) > static_cast<int>(c.step)) {
    Close(c, t);
    // A step skipped (no comparison line before the sampling) took no time.
    if (c.step == StudyStep::kSearch && step == StudyStep::kSampling) c.comparison_seconds = 0.0;
    c.step = step;
    if (step == StudyStep::kComparison) {
      c.comparison.start = t;
      c.comparison.points.push_back({});
    } else {
      c.sampling_start = t;
    }
  }
  const double model = std::max(0.0, model_seconds);
  if (c.step == StudyStep::kSearch) {
    c.search.points.push_back({t - c.search.start, static_cast<double>(queries), model,
                               static_cast<double>(front_size)});
    c.front_size = front_size;
  } else if (c.step == StudyStep::kComparison) {
    c.comparison.points.push_back({t - c.comparison.start, static_cast<double>(queries), model});
    c.comparison_front = front_size;
  } else if (front_size > 0) {
    c.front_size = front_size;  // the nominal front to be sampled
  }
}

std::optional<StudyTimeLeft::Fit> StudyTimeLeft::FitOf(const Trace& trace) const {
  if (trace.points.empty()) return std::nullopt;
  const Point& last = trace.points.back();
  if (!(last.q > 0) || !(last.t > 0)) return std::nullopt;
  Fit f;
  // The model time: mn at qn, then at its rate since half the queries
  // (the last point at or below half of them).
  f.mn = std::min(last.model, last.t);
  f.qn = last.q;
  const Point* half = &trace.points.front();
  for (const Point& p : trace.points)
    if (p.q <= last.q / 2) half = &p;
  if (last.q > half->q) f.m = std::max(0.0, f.mn - half->model) / (last.q - half->q);
  // The evaluations' time (wall time less model time), at a constant cost
  // after the first round (the design: many evaluations at once, none of
  // the model's); before there is a second round, the first one's rate.
  const Point* base = nullptr;
  for (const Point& p : trace.points) {
    if (p.q > 0) {
      base = &p;
      break;
    }
  }
  const double un = last.t - f.mn;
  const double u1 = base->t - std::min(base->model, base->t);
  if (last.q > base->q && un > u1) {
    f.u1 = u1;
    f.q1 = base->q;
    f.a = (un - u1) / (last.q - base->q);
  } else {
    f.a = std::max(0.0, un) / last.q;
  }
  return f;
}

namespace {

double SearchCap(const StudyShape& s) {
  if (!(s.seconds > 0)) return 1e300;
  return s.comparison ? s.seconds * kRobustSearchShare : s.seconds;
}

// The front size `trace` had at q queries (linear between its points; its
// last beyond them); nullopt without points.
template <typename P>
std::optional<double> FrontAt(const std::vector<P>& points, double q) {
  if (points.empty()) return std::nullopt;
  for (std::size_t k = 1; k < points.size(); ++k) {
    const double f0 = points[k - 1].front, q0 = points[k - 1].q;
    const double f1 = points[k].front, q1 = points[k].q;
    if (q <= q1) return q1 > q0 ? f0 + (f1 - f0) * (q - q0) / (q1 - q0) : f1;
  }
  return points.back().front;
}

// The time `trace` took to reach q queries (linear between its points);
// nullopt beyond its last point.
template <typename P>
std::optional<double> TimeAt(const std::vector<P>& points, double q) {
  for (std::size_t k = 1; k < points.size(); ++k) {
    const double t0 = points[k - 1].t, q0 = points[k - 1].q;
    const double t1 = points[k].t, q1 = points[k].q;
    if (q <= q1) return q1 > q0 ? t0 + (t1 - t0) * (q - q0) / (q1 - q0) : t1;
  }
  return std::nullopt;
}

}  // namespace

std::optional<double> StudyTimeLeft::StepLeft(const Trace& trace, const Trace* previous,
                                              std::optional<double> previous_seconds,
                                              std::optional<double> predicted) const {
  const double e = static_cast<double>(shape_.evaluations);
  const double at = trace.points.empty() ? 0.0 : trace.points.back().q;
  const double elapsed = now_ - trace.start;
  // The same step of the previous controller, at this one's pace: its time
  // profile (cheap design rounds, dearer refinements) scaled by how much
  // slower or faster this one has been so far.
  if (previous && previous_seconds) {
    if (!(at > 0)) return std::max(0.0, *previous_seconds - elapsed);
    const std::optional<double> then = TimeAt(previous->points, at);
    if (then && *then > 0 && elapsed > 0) return std::max(0.0, (*previous_seconds - *then) * elapsed / *then);
  }
  // This step's own history once it has a quarter of its evaluations (its
  // first rounds say little of the growth to come); before that what the
  // earlier steps predict, less the time it has run.
  const std::optional<Fit> f = FitOf(trace);
  if (f && (!predicted || at >= e / 4)) return std::max(0.0, f->At(e) - f->At(at));
  if (!predicted) return std::nullopt;
  return std::max(0.0, *predicted - elapsed);
}

double StudyTimeLeft::NominalShare() const {
  return std::min(1.0, kNominalRunsPerRobust / std::max(1, shape_.samples));
}

std::size_t StudyTimeLeft::NominalFrontSize() const {
  if (!current_) return 0;
  const Controller& c = *current_;
  if (c.step == StudyStep::kSampling) return c.front_size;
  const double e = static_cast<double>(shape_.evaluations);
  // In the comparison: its own front so far, grown in proportion to its
  // evaluations (the first rounds' fronts are too small to say much).
  const double q = c.comparison.points.empty() ? 0.0 : c.comparison.points.back().q;
  if (c.step == StudyStep::kComparison && q >= e / 4 && c.comparison_front > 0)
    return static_cast<std::size_t>(std::min(e, std::round(static_cast<double>(c.comparison_front) * e / q)));
  // Before it: the previous controller's nominal front, scaled by this
  // robust front against that one's at the same evaluation count.
  const double at = c.search.points.empty() ? 0.0 : c.search.points.back().q;
  if (!done_.empty() && done_.back().front_size > 0) {
    const Controller& p = done_.back();
    const double nominal = static_cast<double>(p.front_size);
    const double q_now = c.step == StudyStep::kSearch ? at : e;
    const std::optional<double> then = FrontAt(p.search.points, q_now);
    if (!then || !(*then > 0) || !(c.front_size > 0)) return p.front_size;
    return static_cast<std::size_t>(std::round(nominal * static_cast<double>(c.front_size) / *then));
  }
  // The first controller: a share of the robust front, the front so far
  // grown in proportion to the evaluations.
  const double robust = c.step == StudyStep::kSearch && at > 0
                            ? std::min(e, static_cast<double>(c.front_size) * e / at)
                            : static_cast<double>(c.front_size);
  return static_cast<std::size_t>(std::round(kNominalFrontShare * robust));
}

std::optional<double> StudyTimeLeft::SearchTotal() const {
  if (!done_.empty() && done_.back().search_seconds) return *done_.back().search_seconds;
  if (!current_) return std::nullopt;
  const std::optional<Fit> f = FitOf(current_->search);
  if (!f) return std::nullopt;
  return std::min(f->At(static_cast<double>(shape_.evaluations)), SearchCap(shape_));
}

std::optional<double> StudyTimeLeft::ComparisonTotal() const {
  for (auto it = done_.rbegin(); it != done_.rend(); ++it)
    if (it->comparison_seconds) return *it->comparison_seconds;
  if (!current_) return std::nullopt;
  const double e = static_cast<double>(shape_.evaluations);
  if (current_->step == StudyStep::kComparison && current_->comparison.points.back().q >= e / 4) {
    if (const std::optional<Fit> f = FitOf(current_->comparison)) return f->At(e);
  }
  // From the search: a nominal run per evaluation, the same model time.
  std::optional<Fit> f = FitOf(current_->search);
  if (!f && !done_.empty()) f = FitOf(done_.back().search);
  if (!f) return std::nullopt;
  return f->a * NominalShare() * e + f->Model(e);
}

std::optional<double> StudyTimeLeft::SamplingTotal(std::size_t front_size) const {
  const double points = static_cast<double>(front_size);
  for (auto it = done_.rbegin(); it != done_.rend(); ++it)
    if (it->sampling_seconds && it->front_size > 0)
      return *it->sampling_seconds / static_cast<double>(it->front_size) * points;
  std::optional<Fit> f;
  if (current_) f = FitOf(current_->search);
  if (!f && !done_.empty()) f = FitOf(done_.back().search);
  if (!f) return std::nullopt;
  // A robust evaluation per point: the search's cost per evaluation
  // without its model time.
  return f->a * points;
}

std::optional<double> StudyTimeLeft::SecondsLeft() const {
  if (!current_) return std::nullopt;
  const Controller& c = *current_;
  const double budget = shape_.seconds > 0 ? shape_.seconds : 1e300;
  const std::size_t nominal_front = NominalFrontSize();
  const Controller* previous = done_.empty() ? nullptr : &done_.back();
  // What is left of this controller.
  double left = 0.0;
  if (c.step == StudyStep::kSearch) {
    const std::optional<double> search_left =
        StepLeft(c.search, previous ? &previous->search : nullptr,
                 previous ? previous->search_seconds : std::nullopt, std::nullopt);
    if (!search_left) return std::nullopt;
    const double cap = std::max(0.0, SearchCap(shape_) - (now_ - c.search.start));
    left = std::min(*search_left, cap);
    if (shape_.comparison) {
      const std::optional<double> comparison = ComparisonTotal();
      const std::optional<double> sampling = SamplingTotal(nominal_front);
      if (!comparison || !sampling) return std::nullopt;
      left += *comparison + *sampling;
    }
  } else if (c.step == StudyStep::kComparison) {
    std::optional<double> predicted;
    if (const std::optional<Fit> f = FitOf(c.search)) {
      const double e = static_cast<double>(shape_.evaluations);
      predicted = f->a * NominalShare() * e + f->Model(e);
    }
    const std::optional<double> comparison_left =
        StepLeft(c.comparison, previous ? &previous->comparison : nullptr,
                 previous ? previous->comparison_seconds : std::nullopt, predicted);
    const std::optional<double> sampling = SamplingTotal(nominal_front);
    if (!comparison_left || !sampling) return std::nullopt;
    left = *comparison_left + *sampling;
  } else {
    const std::optional<double> sampling = SamplingTotal(nominal_front);
    if (!sampling) return std::nullopt;
    left = std::max(0.0, *sampling - (now_ - c.sampling_start));
  }
  left = std::min(left, std::max(0.0, budget - (now_ - c.start)));
  // The controllers not started yet.
  const int after = std::max(0, shape_.controllers - index_ - 1);
  if (after > 0) {
    const std::optional<double> search = SearchTotal();
    if (!search) return std::nullopt;
    double each = std::min(*search, SearchCap(shape_));
    if (shape_.comparison) {
      const std::optional<double> comparison = ComparisonTotal();
      const std::optional<double> sampling = SamplingTotal(nominal_front);
      if (!comparison || !sampling) return std::nullopt;
      each += *comparison + *sampling;
    }
    left += after * std::min(each, budget);
  }
  return left;
}

}  // namespace cleggtune::tuning
