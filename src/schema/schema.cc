#include "cleggtune/schema/schema.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "cleggtune/common/number_format.h"

namespace cleggtune {

Range Range::GreaterThan(double lo, std::string lo_name) {
  Range r;
  r.lo_ = lo;
  r.lo_open_ = true;
  r.lo_name_ = std::move(lo_name);
  return r;
}

Range Range::AtLeast(double lo, std::string lo_name) {
  Range r;
  r.lo_ = lo;
  r.lo_name_ = std::move(lo_name);
  return r;
}

Range Range::AtMost(double hi, std::string hi_name) {
  Range r;
  r.hi_ = hi;
  r.hi_name_ = std::move(hi_name);
  return r;
}

Range Range::Closed(double lo, double hi) {
  Range r;
  r.lo_ = lo;
  r.hi_ = hi;
  return r;
}

bool Range::Contains(double value) const {
  if (std::isnan(value)) return false;
  if (lo_ && (lo_open_ ? !(value > *lo_) : !(value >= *lo_))) return false;
  if (hi_ && (hi_open_ ? !(value < *hi_) : !(value <= *hi_))) return false;
  return true;
}

std::string Range::Describe() const {
  auto bound = [](double v, const std::string& name) {
    return name.empty() ? YamlNumber(v) : name + " (" + YamlNumber(v) + ")";
  };
  if (lo_ && hi_ && lo_name_.empty() && hi_name_.empty()) {
    return std::string("in ") + (lo_open_ ? "(" : "[") + YamlNumber(*lo_) + ", " +
           YamlNumber(*hi_) + (hi_open_ ? ")" : "]");
  }
  std::string out;
  if (lo_) out += std::string(lo_open_ ? "> " : ">= ") + bound(*lo_, lo_name_);
  if (hi_)
    out +=
        std::string(out.empty() ? "" : " and ") + (hi_open_ ? "< " : "<= ") + bound(*hi_, hi_name_);
  return out;
}


Range Range::And(const Range& other) const {
  Range r = *this;
  if (other.lo_ && (!r.lo_ || *other.lo_ > *r.lo_ || (*other.lo_ == *r.lo_ && other.lo_open_))) {
    r.lo_ = other.lo_;
    r.lo_open_ = other.lo_open_;
    r.lo_name_ = other.lo_name_;
  }
  if (other.hi_ && (!r.hi_ || *other.hi_ < *r.hi_ || (*other.hi_ == *r.hi_ && other.hi_open_))) {
    r.hi_ = other.hi_;
    r.hi_open_ = other.hi_open_;
    r.hi_name_ = other.hi_name_;
  }
  return r;
}

}  // namespace cleggtune
