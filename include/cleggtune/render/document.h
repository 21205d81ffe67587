// A small document model (headings, paragraphs, tables, lists, code,
// figures with captions) rendered to Markdown and to one self-contained HTML
// page (CSS inline, each figure's PNG embedded as base64), so that a report
// is written once and read either in a repository browser or in a web
// browser with no files beside it.
//
// Text may carry inline markup, written as in Markdown: `code`, **bold**,
// *italic*. The Markdown renderer passes it through; the HTML renderer turns
// it into <code>, <strong>, <em> and escapes everything else.
#pragma once

#include <string>
#include <vector>

namespace cleggtune {

// A figure drawn elsewhere; the document refers to its files by paths
// relative to the document's own directory.
//  - png set: Markdown shows the PNG (and links the SVG when set); HTML
//    embeds the PNG as base64.
//  - png empty, svg set: Markdown shows the SVG; HTML embeds the SVG file
//    as a data: URI (percent-encoded text, which stays compressible in git,
//    unlike base64).
//  - inline_svg set (SVG markup, no XML prolog): HTML writes it into the page
//    as is, so that its <title> elements show on hover; Markdown shows the
//    `svg` file.
struct DocumentFigure {
  std::string id;          // anchor and alternative text
  std::string caption;     // inline markup allowed
  std::string png;         // e.g. "figures/fig3.png" ("" = none)
  std::string svg;         // e.g. "figures/fig3.svg" ("" = none)
  std::string inline_svg;  // "" = none
};

// How a table's Markdown marks its columns: kNumbers aligns every column
// after the first right (`---:`, tables of numbers labelled by their first
// column); kPlain writes `---` and leaves the alignment to the viewer. (The
// HTML page aligns both as kNumbers.)
enum class TableStyle { kNumbers, kPlain };

struct DocumentBlock {
  enum Kind { kHeading, kParagraph, kTable, kFigure, kCode, kList } kind = kParagraph;
  int level = 0;                               // heading: 1 = title
  std::string text;                            // heading, paragraph, code
  std::string language;                        // code: the Markdown fence's info string
  std::vector<std::vector<std::string>> rows;  // table: the first row is the header
  TableStyle table_style = TableStyle::kNumbers;
  std::vector<std::string> items;              // list
  DocumentFigure figure;
};

class Document {
 public:
  void Heading(int level, const std::string& text);
  void Paragraph(const std::string& text);
  // The first row is the header; the first column is aligned left, the
  // others right (tables of numbers labelled by their first column), unless
  // `style` is kPlain.
  void Table(std::vector<std::vector<std::string>> rows, TableStyle style = TableStyle::kNumbers);
  void List(std::vector<std::string> items);
  void Code(const std::string& text, const std::string& language = "");
  void Figure(DocumentFigure figure);

  const std::vector<DocumentBlock>& blocks() const { return blocks_; }

 private:
  std::vector<DocumentBlock> blocks_;
};

std::string RenderMarkdown(const Document& doc);

// One HTML page titled `title`; each figure's PNG (or SVG, see
// DocumentFigure) is read from `dir`/<path> and embedded. Throws
// std::runtime_error when a figure's file cannot be read. The page marks itself with how many images decoded
// (body[data-figures-loaded="n/m"]) and says so when some did not.
std::string RenderHtml(const Document& doc, const std::string& title, const std::string& dir);

// `text` for HTML text or a double-quoted attribute (& < > " escaped).
std::string HtmlEscape(const std::string& text);

// RFC 4648 base64 (with '=' padding).
std::string Base64(const std::string& bytes);

// `text` for a data: URI inside a double-quoted HTML attribute: the bytes
// '%', '#', '"', '&', '<', '>', controls and non-ASCII as %XX, the rest as
// they are.
std::string PercentEncode(const std::string& text);

}  // namespace cleggtune
