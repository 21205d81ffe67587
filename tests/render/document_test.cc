// The document model: what each block renders to in Markdown and in HTML,
// inline markup and escaping, and figures embedded from their PNG files.
#include "cleggtune/render/document.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace cleggtune {
namespace {

namespace fs = std::filesystem;

TEST(Base64, EncodesTheRfc4648Vectors) {
  EXPECT_EQ(Base64(""), "");
  EXPECT_EQ(Base64("f"), "Zg==");
  EXPECT_EQ(Base64("fo"), "Zm8=");
  EXPECT_EQ(Base64("foo"), "Zm9v");
  EXPECT_EQ(Base64("foob"), "Zm9vYg==");
  EXPECT_EQ(Base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(Base64("foobar"), "Zm9vYmFy");
  // Bytes above 0x7f: the start of every PNG file.
  EXPECT_EQ(Base64("\x89PNG\r\n"), "iVBORw0K");
}

Document Sample() {
  Document doc;
  doc.Heading(1, "Title `x`");
  doc.Paragraph("A **bold** and *italic* claim with a < b & `a|b`.");
  doc.Table({{"metric", "value"}, {"IAE", "0.5"}, {"a|b", "1"}});
  doc.List({"one", "`two`"});
  doc.Code("key: 1\n", "yaml");
  doc.Code("no newline");
  return doc;
}

TEST(Document, RendersEachBlockAsMarkdown) {
  EXPECT_EQ(RenderMarkdown(Sample()),
            "# Title `x`\n\n"
            "A **bold** and *italic* claim with a < b & `a|b`.\n\n"
            "| metric | value |\n|---|---:|\n| IAE | 0.5 |\n| a\\|b | 1 |\n\n"
            "- one\n- `two`\n\n"
            "```yaml\nkey: 1\n```\n\n"
            "```\nno newline\n```\n\n");
}

TEST(Document, RendersEachBlockAsHtmlWithInlineMarkupAndEscapes) {
  const std::string html = RenderHtml(Sample(), "A & B", ".");
  EXPECT_EQ(html.rfind("<!DOCTYPE html>\n", 0), 0u);
  EXPECT_NE(html.find("<title>A &amp; B</title>"), std::string::npos);
  EXPECT_NE(html.find("<h1 id=\"title--x-\">Title <code>x</code></h1>\n"), std::string::npos) << html;
  EXPECT_NE(html.find("<p>A <strong>bold</strong> and <em>italic</em> claim with a &lt; b &amp; "
                      "<code>a|b</code>.</p>\n"),
            std::string::npos);
  EXPECT_NE(html.find("<div class=\"table\"><table>\n<tr><th>metric</th><th>value</th></tr>\n<tr><td>IAE</td><td>0.5</td></tr>\n"
                      "<tr><td>a|b</td><td>1</td></tr>\n</table></div>\n"),
            std::string::npos);
  EXPECT_NE(html.find("<ul>\n<li>one</li>\n<li><code>two</code></li>\n</ul>\n"), std::string::npos);
  EXPECT_NE(html.find("<pre>key: 1\n</pre>\n<pre>no newline</pre>\n"), std::string::npos);
  EXPECT_EQ(html.substr(html.size() - 16), "</body>\n</html>\n");
}

TEST(Document, FigureLinksItsFilesInMarkdownAndEmbedsThePngInHtml) {
  const fs::path dir = fs::temp_directory_path() / ("cleggtune-document-" + std::to_string(::getpid()));
  fs::create_directories(dir / "figures");
  std::ofstream(dir / "figures/f.png", std::ios::binary) << "\x89PNG\r\n";
  Document doc;
  doc.Figure({"f", "The *caption*", "figures/f.png", "figures/f.svg", ""});
  doc.Figure({"g", "No SVG", "figures/f.png", "", ""});
  EXPECT_EQ(RenderMarkdown(doc),
            "![f](figures/f.png)\n\n*The *caption** ([SVG](figures/f.svg))\n\n"
            "![g](figures/f.png)\n\n*No SVG*\n\n");
  const std::string html = RenderHtml(doc, "t", dir.string());
  EXPECT_NE(html.find("<figure id=\"f\"><img alt=\"f\" src=\"data:image/png;base64,iVBORw0K\">\n"
                      "<figcaption>The <em>caption</em></figcaption></figure>\n"),
            std::string::npos)
      << html;
  // A missing PNG is an error naming the file, not an empty image.
  try {
    RenderHtml(doc, "t", (dir / "nowhere").string());
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("nowhere/figures/f.png"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(Document, PercentEncodesWhatWouldEndAnAttributeOrStartMarkup) {
  EXPECT_EQ(PercentEncode("<svg a=\"1\">100% & #x\n\xc2\xb7</svg>"),
            "%3Csvg a=%221%22%3E100%25 %26 %23x%0A%C2%B7%3C/svg%3E");
  EXPECT_EQ(PercentEncode("plain text: 1,2;3"), "plain text: 1,2;3");
}

TEST(Document, SvgOnlyFigureIsShownByMarkdownAndEmbeddedAsTextInHtml) {
  const fs::path dir = fs::temp_directory_path() / ("cleggtune-document-svg-" + std::to_string(::getpid()));
  fs::create_directories(dir / "figures");
  std::ofstream(dir / "figures/s.svg") << "<svg width=\"10\"><title>a</title></svg>";
  Document doc;
  doc.Figure({"s", "SVG only", "", "figures/s.svg", ""});
  doc.Figure({"i", "Inline", "", "figures/s.svg", "<svg id=\"inl\"><circle><title>kD = 2</title></circle></svg>"});
  EXPECT_EQ(RenderMarkdown(doc), "![s](figures/s.svg)\n\n*SVG only*\n\n![i](figures/s.svg)\n\n*Inline*\n\n");
  const std::string html = RenderHtml(doc, "t", dir.string());
  EXPECT_NE(html.find("<figure id=\"s\"><img alt=\"s\" src=\"data:image/svg+xml;charset=utf-8,"
                      "%3Csvg width=%2210%22%3E%3Ctitle%3Ea%3C/title%3E%3C/svg%3E\">\n<figcaption>SVG only"),
            std::string::npos)
      << html;
  // The inline SVG is written as markup (its <title>s show on hover), not read from the file.
  EXPECT_NE(html.find("<figure id=\"i\"><svg id=\"inl\"><circle><title>kD = 2</title></circle></svg>\n"
                      "<figcaption>Inline</figcaption></figure>"),
            std::string::npos)
      << html;
  fs::remove_all(dir);
}

TEST(Document, TableOfManyColumnsGetsTheWideClass) {
  Document doc;
  doc.Table({{"a", "b", "c", "d", "e", "f", "g", "h", "i"}, {"1", "2", "3", "4", "5", "6", "7", "8", "9"}});
  doc.Table({{"a", "b"}, {"1", "2"}});
  const std::string html = RenderHtml(doc, "t", ".");
  EXPECT_NE(html.find("<div class=\"table wide\"><table>\n<tr><th>a</th>"), std::string::npos);
  EXPECT_NE(html.find("<div class=\"table\"><table>\n<tr><th>a</th><th>b</th></tr>"), std::string::npos);
  // The CSS lets the container scroll sideways rather than the page.
  EXPECT_NE(html.find(".table { overflow-x: auto;"), std::string::npos);
}

}  // namespace
}  // namespace cleggtune
