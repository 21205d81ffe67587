// The number formats of cleggtune's text outputs, in one place. Each writes
// exactly what the C library's printf conversion of the same name writes
// (and what an iostream with the matching precision / floatfield writes), so
// the reports, tables and logs read the same whatever produced them:
//
//   Significant(v, 5)     "%.5g":  0.12346, 1.2346e+05, 28, nan, -inf
//   Fixed(v, 2)           "%.2f":  43.55, 0.00, 12345.68
//   ShortestRoundTrip(v)  std::to_chars: the fewest digits that read back
//                         to the same double (0.1, 27.999999999999996);
//                         "nan", "inf", "-inf"
//
// The overloads with `non_finite` write that text instead of NaN or +-inf
// (the report tables say "n/a", gnuplot data files need "NaN").
#pragma once

#include <string>
#include <string_view>

namespace cleggtune {

// printf "%.<digits>g": `digits` significant digits, trailing zeros dropped,
// exponent form below 1e-4 or from 10^digits on.
std::string Significant(double v, int digits);
std::string Significant(double v, int digits, std::string_view non_finite);
// Appends Significant(v, digits) to `out` (no temporary string: for logs
// written sample by sample).
void AppendSignificant(std::string& out, double v, int digits);

// printf "%.<digits>f": `digits` digits after the decimal point.
std::string Fixed(double v, int digits);
std::string Fixed(double v, int digits, std::string_view non_finite);

// std::to_chars (shortest round trip); "nan", "inf", "-inf" for non-finite v.
std::string ShortestRoundTrip(double v);
// Appends ShortestRoundTrip(v) to `out` (no temporary string).
void AppendShortest(std::string& out, double v);
// ShortestRoundTrip as a YAML number: ".inf", "-.inf", ".nan", and "1.0e-08"
// for an exponent without a point (the YAML writer's and the messages' form).
std::string YamlNumber(double v);

}  // namespace cleggtune
