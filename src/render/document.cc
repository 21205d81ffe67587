#include "cleggtune/render/document.h"

#include <cctype>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace cleggtune {
std::string HtmlEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

namespace {

// Inline markup shared by both renderers: `code`, **bold** and *italic*.
std::string HtmlInline(const std::string& s) {
  std::string o;
  bool code = false, bold = false, italic = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '`') {
      o += code ? "</code>" : "<code>";
      code = !code;
    } else if (!code && s.compare(i, 2, "**") == 0) {
      o += bold ? "</strong>" : "<strong>";
      bold = !bold;
      ++i;
    } else if (!code && s[i] == '*') {
      o += italic ? "</em>" : "<em>";
      italic = !italic;
    } else {
      o += HtmlEscape(std::string(1, s[i]));
    }
  }
  if (code) o += "</code>";
  if (italic) o += "</em>";
  if (bold) o += "</strong>";
  return o;
}

// A table cell: '|' would end the cell.
std::string MdCell(const std::string& s) {
  std::string o;
  for (char c : s) o += c == '|' ? std::string("\\|") : std::string(1, c);
  return o;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

const char* kCss = R"(
body { font-family: -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; max-width: 1280px;
       margin: 2em auto; padding: 0 1em; color: #222; line-height: 1.45; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ddd; padding-bottom: .2em; margin-top: 2em; }
table { border-collapse: collapse; margin: 0; font-size: .9em; }
th, td { border: 1px solid #ccc; padding: .25em .6em; text-align: right; }
th { background: #f3f3f3; } td:first-child, th:first-child { text-align: left; }
.table { overflow-x: auto; margin: 1em 0; max-width: 100%; }
.table.wide table { font-size: .78em; }
.table.wide th, .table.wide td { padding: .2em .35em; }
.table.wide th { white-space: normal; vertical-align: bottom; }
.table.wide td { white-space: nowrap; }
code { background: #f5f5f5; padding: 0 .2em; border-radius: 3px; }
pre { background: #f7f7f7; padding: 1em; overflow-x: auto; font-size: .85em; }
figure { margin: 1.5em 0; } figure img, figure svg { max-width: 100%; height: auto; border: 1px solid #eee; }
figcaption { font-size: .9em; color: #444; }
.warning { background: #fee; border: 1px solid #c00; padding: .5em; }
)";

// Marks the page with how many figures decoded (data-figures-loaded="n/m"),
// and says so on the page when some did not.
const char* kImageCheck = R"(
window.addEventListener('load', function () {
  var imgs = document.images, ok = 0;
  for (var i = 0; i < imgs.length; ++i) if (imgs[i].complete && imgs[i].naturalWidth > 0) ++ok;
  document.body.setAttribute('data-figures-loaded', ok + '/' + imgs.length);
  if (ok < imgs.length) {
    var p = document.createElement('p');
    p.className = 'warning';
    p.textContent = (imgs.length - ok) + ' of ' + imgs.length + ' figures failed to load.';
    document.body.insertBefore(p, document.body.firstChild);
  }
});
)";

}  // namespace

void Document::Heading(int level, const std::string& text) {
  DocumentBlock b;
  b.kind = DocumentBlock::kHeading;
  b.level = level;
  b.text = text;
  blocks_.push_back(std::move(b));
}

void Document::Paragraph(const std::string& text) {
  DocumentBlock b;
  b.kind = DocumentBlock::kParagraph;
  b.text = text;
  blocks_.push_back(std::move(b));
}

void Document::Table(std::vector<std::vector<std::string>> rows, TableStyle style) {
  DocumentBlock b;
  b.kind = DocumentBlock::kTable;
  b.rows = std::move(rows);
  b.table_style = style;
  blocks_.push_back(std::move(b));
}

void Document::List(std::vector<std::string> items) {
  DocumentBlock b;
  b.kind = DocumentBlock::kList;
  b.items = std::move(items);
  blocks_.push_back(std::move(b));
}

void Document::Code(const std::string& text, const std::string& language) {
  DocumentBlock b;
  b.kind = DocumentBlock::kCode;
  b.text = text;
  b.language = language;
  blocks_.push_back(std::move(b));
}

void Document::Figure(DocumentFigure figure) {
  DocumentBlock b;
  b.kind = DocumentBlock::kFigure;
  b.figure = std::move(figure);
  blocks_.push_back(std::move(b));
}

std::string RenderMarkdown(const Document& doc) {
  std::ostringstream o;
  for (const DocumentBlock& b : doc.blocks()) {
    switch (b.kind) {
      case DocumentBlock::kHeading:
        o << std::string(static_cast<std::size_t>(b.level), '#') << " " << b.text << "\n\n";
        break;
      case DocumentBlock::kParagraph: o << b.text << "\n\n"; break;
      case DocumentBlock::kCode:
        o << "```" << b.language << "\n"
          << b.text << (b.text.empty() || b.text.back() != '\n' ? "\n" : "") << "```\n\n";
        break;
      case DocumentBlock::kList:
        for (const std::string& item : b.items) o << "- " << item << "\n";
        o << "\n";
        break;
      case DocumentBlock::kTable: {
        if (b.rows.empty()) break;
        for (std::size_t r = 0; r < b.rows.size(); ++r) {
          o << "|";
          for (const std::string& c : b.rows[r]) o << " " << MdCell(c) << " |";
          o << "\n";
          if (r == 0) {
            o << "|";
            for (std::size_t c = 0; c < b.rows[0].size(); ++c)
              o << (c == 0 || b.table_style == TableStyle::kPlain ? "---|" : "---:|");
            o << "\n";
          }
        }
        o << "\n";
        break;
      }
      case DocumentBlock::kFigure: {
        const DocumentFigure& f = b.figure;
        o << "![" << f.id << "](" << (f.png.empty() ? f.svg : f.png) << ")\n\n*" << f.caption << "*";
        if (!f.png.empty() && !f.svg.empty()) o << " ([SVG](" << f.svg << "))";
        o << "\n\n";
        break;
      }
    }
  }
  return o.str();
}

std::string RenderHtml(const Document& doc, const std::string& title, const std::string& dir) {
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" << HtmlEscape(title)
    << "</title>\n<style>" << kCss << "</style>\n<script>" << kImageCheck << "</script>\n</head>\n<body>\n";
  for (const DocumentBlock& b : doc.blocks()) {
    switch (b.kind) {
      case DocumentBlock::kHeading: {
        // The anchor: the heading lower-cased, every other character '-'.
        std::string id;
        for (char c : b.text)
          id += std::isalnum(static_cast<unsigned char>(c)) ? static_cast<char>(std::tolower(c)) : '-';
        o << "<h" << b.level << " id=\"" << id << "\">" << HtmlInline(b.text) << "</h" << b.level << ">\n";
        break;
      }
      case DocumentBlock::kParagraph: o << "<p>" << HtmlInline(b.text) << "</p>\n"; break;
      case DocumentBlock::kCode: o << "<pre>" << HtmlEscape(b.text) << "</pre>\n"; break;
      case DocumentBlock::kList:
        o << "<ul>\n";
        for (const std::string& item : b.items) o << "<li>" << HtmlInline(item) << "</li>\n";
        o << "</ul>\n";
        break;
      case DocumentBlock::kTable:
        // In a container that scrolls sideways rather than the page; a table
        // of many columns (Table 1: 13) in a smaller font with wrapping
        // headers, so that it fits the page.
        o << "<div class=\"table" << (!b.rows.empty() && b.rows[0].size() > 8 ? " wide" : "") << "\"><table>\n";
        for (std::size_t r = 0; r < b.rows.size(); ++r) {
          o << "<tr>";
          for (const std::string& c : b.rows[r])
            o << (r == 0 ? "<th>" : "<td>") << HtmlInline(c) << (r == 0 ? "</th>" : "</td>");
          o << "</tr>\n";
        }
        o << "</table></div>\n";
        break;
      case DocumentBlock::kFigure: {
        const DocumentFigure& f = b.figure;
        o << "<figure id=\"" << f.id << "\">";
        if (!f.inline_svg.empty()) {
          o << f.inline_svg;
        } else if (!f.png.empty()) {
          o << "<img alt=\"" << HtmlEscape(f.id) << "\" src=\"data:image/png;base64,"
            << Base64(ReadFile(dir + "/" + f.png)) << "\">";
        } else {
          o << "<img alt=\"" << HtmlEscape(f.id) << "\" src=\"data:image/svg+xml;charset=utf-8,"
            << PercentEncode(ReadFile(dir + "/" + f.svg)) << "\">";
        }
        o << "\n<figcaption>" << HtmlInline(f.caption) << "</figcaption></figure>\n";
        break;
      }
    }
  }
  o << "</body>\n</html>\n";
  return o.str();
}

std::string PercentEncode(const std::string& text) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  out.reserve(text.size() + text.size() / 8);
  for (char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c >= 0x7f || c == '%' || c == '#' || c == '"' || c == '&' || c == '<' || c == '>') {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += ch;
    }
  }
  return out;
}

std::string Base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8) |
                       static_cast<unsigned char>(in[i + 2]);
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += t[(v >> 6) & 63];
    out += t[v & 63];
  }
  if (i < in.size()) {
    unsigned v = static_cast<unsigned char>(in[i]) << 16;
    if (i + 1 < in.size()) v |= static_cast<unsigned char>(in[i + 1]) << 8;
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += i + 1 < in.size() ? t[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

}  // namespace cleggtune
