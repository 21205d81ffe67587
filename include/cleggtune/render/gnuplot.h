// Figures through gnuplot (a subprocess): one script body drawn to both SVG
// and PNG, each written atomically. The library never prints; gnuplot's own
// messages are captured and returned in the exception on failure.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace cleggtune {

struct Figure {
  std::string stem;     // output path without extension: writes stem.svg and stem.png
  std::string body;     // gnuplot commands after `set terminal/output` (plot, splot, ...)
  int width = 900;      // pixels
  int height = 600;
  // Data blocks: name -> text; written to temporary files that the body can
  // use as '$DIR/<name>' via the gnuplot variable `datadir` ("plot datadir.'/a.dat'").
  std::vector<std::pair<std::string, std::string>> data;
};

// The text of a gnuplot single-quoted string literal ('...'), for every
// string that reaches a script (names, titles, labels, paths): a quote is
// doubled (the one escape gnuplot knows there; backslashes are literal), and
// every control character but tab becomes a space (a line break would end
// the string, and gnuplot would run the rest of the text as commands).
// Enhanced-text markup (^ _ { } @ &) is not escaped: print such text with
// `noenhanced`.
std::string GnuplotEscape(std::string_view text);
// GnuplotEscape(text) between single quotes: "it's" -> 'it''s'.
std::string GnuplotQuote(std::string_view text);

// True when a gnuplot executable is on PATH (searched directly: no shell).
bool GnuplotAvailable();

// `gnuplot --version` ("gnuplot 5.4 patchlevel 4"), or "" when there is no
// gnuplot or it fails. Throws Cancelled on Ctrl-C.
std::string GnuplotVersion();

// Draws the figure to stem.svg and stem.png (gnuplot run through RunChild,
// common/subprocess.h). Throws std::runtime_error with gnuplot's stderr when
// gnuplot fails or is missing, and Cancelled when the cancellation flag is
// set before or while gnuplot runs or gnuplot died of SIGINT: the targets
// are then untouched. Callers that turn a failed figure into a note must let
// Cancelled through.
void DrawFigure(const Figure& figure);

}  // namespace cleggtune
