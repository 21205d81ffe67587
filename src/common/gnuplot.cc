#include "cleggtune/common/gnuplot.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include <sys/wait.h>

#include "cleggtune/common/atomic_file.h"

namespace cleggtune {
namespace fs = std::filesystem;

namespace {

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') q += "''";
    else q += c;
  }
  return q + "'";
}

}  // namespace

bool GnuplotAvailable() {
  return std::system("command -v gnuplot > /dev/null 2>&1") == 0;
}

void DrawFigure(const Figure& figure) {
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
  script << "datadir = " << Quote(dir.string()) << "\n"
         << "set terminal svg size " << figure.width << "," << figure.height
         << " dynamic enhanced font 'Sans,11' background rgb 'white'\n"
         << "set output " << Quote(svg.string()) << "\n"
         << figure.body << "\n"
         << "unset output\n"
         << "set terminal pngcairo size " << figure.width << "," << figure.height
         << " enhanced font 'Sans,10' background rgb 'white'\n"
         << "set output " << Quote(png.string()) << "\n"
         << "replot\n"
         << "unset output\n";
  // `replot` would repeat only the last plot command; multiplot figures need
  // the body twice, so run it again instead of replot.
  std::string text = script.str();
  const std::string replot = "replot\n";
  text.replace(text.rfind(replot), replot.size(), figure.body + "\n");
  std::ofstream(dir / "figure.gp") << text;

  const std::string cmd = "gnuplot " + Quote((dir / "figure.gp").string()) + " > " +
                          Quote((dir / "gnuplot.log").string()) + " 2>&1";
  const int status = std::system(cmd.c_str());
  if (status != 0 || !fs::exists(svg) || !fs::exists(png) || fs::file_size(png) == 0) {
    throw std::runtime_error("gnuplot failed for " + figure.stem + ": " +
                             ReadAll(dir / "gnuplot.log"));
  }
  WriteFileAtomic(figure.stem + ".svg", ReadAll(svg));
  WriteFileAtomic(figure.stem + ".png", ReadAll(png));
}

}  // namespace cleggtune
