#include "cleggtune/render/gnuplot.h"

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "cleggtune/common/atomic_file.h"
#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/subprocess.h"

namespace cleggtune {
namespace fs = std::filesystem;

namespace {

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

void AppendEscaped(std::string& q, std::string_view text) {
  for (char c : text) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (c == '\'') q += "''";
    else if ((u < 0x20 && c != '\t') || u == 0x7f) q += ' ';
    else q += c;
  }
}

// gnuplot's SVG, made to display the same everywhere it is opened (a
// browser, a repository page, an <img> in report.html):
//  - the root gets width and height (gnuplot's `dynamic` SVG has only a
//    viewBox, which an <img> without CSS shows at a default 300 x 150);
//  - the font family "Sans" (a fontconfig alias, unknown to browsers off
//    Linux, where it falls back to a serif face) becomes a CSS list;
//  - `with image` plots are embedded PNGs of one pixel per data cell:
//    drawn pixelated, not smoothed into a blur across the cells.
std::string PolishSvg(std::string svg, int width, int height) {
  const std::size_t root = svg.find("<svg");
  if (root != std::string::npos && svg.find(" width=", root) > svg.find('>', root)) {
    svg.insert(root + 4, " width=\"" + std::to_string(width) + "\" height=\"" + std::to_string(height) + "\"");
  }
  auto replace_all = [&](const std::string& from, const std::string& to) {
    for (std::size_t p = svg.find(from); p != std::string::npos; p = svg.find(from, p + to.size()))
      svg.replace(p, from.size(), to);
  };
  replace_all("font-family=\"Sans\"", "font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\"");
  replace_all("<image ", "<image style='image-rendering:pixelated' ");
  return svg;
}

}  // namespace

std::string GnuplotEscape(std::string_view text) {
  std::string q;
  q.reserve(text.size());
  AppendEscaped(q, text);
  return q;
}

std::string GnuplotQuote(std::string_view text) {
  std::string q;
  q.reserve(text.size() + 2);
  q += '\'';
  AppendEscaped(q, text);
  q += '\'';
  return q;
}

bool GnuplotAvailable() { return !FindExecutable("gnuplot").empty(); }

std::string GnuplotVersion() {
  if (!GnuplotAvailable()) return "";
  std::string out;
  ChildOptions options;
  options.captured = &out;
  try {
    const ChildResult r = RunChild({"gnuplot", "--version"}, options);
    if (!r.exited || r.exit_code != 0) return "";
  } catch (const Cancelled&) {
    throw;
  } catch (const std::runtime_error&) {
    return "";  // found but not runnable: as if not there
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

void DrawFigure(const Figure& figure) {
  ThrowIfCancelled();
  std::random_device rd;
  const fs::path dir = fs::temp_directory_path() /
                       ("cleggtune-plot-" + std::to_string(rd()) + std::to_string(rd()));
  fs::create_directories(dir);
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{dir};

  for (const auto& [name, text] : figure.data) {
    std::ofstream(dir / name, std::ios::binary) << text;
  }
  const fs::path svg = dir / "out.svg";
  const fs::path png = dir / "out.png";
  std::ostringstream script;
  // utf8: the units' "m·s", "m²·s" in labels.
  script << "set encoding utf8\n"
         << "datadir = " << GnuplotQuote(dir.string()) << "\n"
         << "set terminal svg size " << figure.width << "," << figure.height
         << " dynamic enhanced font 'Sans,11' background rgb 'white'\n"
         << "set output " << GnuplotQuote(svg.string()) << "\n"
         << figure.body << "\n"
         << "unset output\n"
         << "set terminal pngcairo size " << figure.width << "," << figure.height
         << " enhanced font 'Sans,10' background rgb 'white'\n"
         << "set output " << GnuplotQuote(png.string()) << "\n"
         << "replot\n"
         << "unset output\n";
  // `replot` would repeat only the last plot command; multiplot figures need
  // the body twice, so run it again instead of replot.
  std::string text = script.str();
  const std::string replot = "replot\n";
  text.replace(text.rfind(replot), replot.size(), figure.body + "\n");
  std::ofstream(dir / "figure.gp") << text;

  // No shell; in our process group, so that a Ctrl-C stops gnuplot and us
  // (RunChild throws Cancelled then, and the targets stay untouched).
  ChildOptions options;
  options.output_path = (dir / "gnuplot.log").string();
  ChildResult result;
  try {
    result = RunChild({"gnuplot", (dir / "figure.gp").string()}, options);
  } catch (const Cancelled&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw std::runtime_error("gnuplot failed for " + figure.stem + ": " + e.what());
  }
  if (!result.exited || result.exit_code != 0 || !fs::exists(svg) || !fs::exists(png) || fs::file_size(png) == 0) {
    throw std::runtime_error("gnuplot failed for " + figure.stem + ": " +
                             ReadAll(dir / "gnuplot.log"));
  }
  WriteFileAtomic(figure.stem + ".svg", PolishSvg(ReadAll(svg), figure.width, figure.height));
  WriteFileAtomic(figure.stem + ".png", ReadAll(png));
}

}  // namespace cleggtune
