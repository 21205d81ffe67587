#include "cli/cli_reference.h"

#include <sstream>
#include <string>
#include <vector>

namespace cleggtune::cli {
namespace {

// A table cell: no line breaks, and a literal | escaped.
std::string Cell(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '\n') {
      out += ' ';
    } else if (c == '|') {
      out += "\\|";
    } else {
      out += c;
    }
  }
  return out;
}

bool IsPositional(const CLI::Option& opt) {
  return opt.get_positional() && opt.get_lnames().empty() && opt.get_snames().empty();
}

std::string OptionNames(const CLI::Option& opt) {
  std::string names;
  for (const std::string& n : opt.get_snames()) names += (names.empty() ? "" : ", ") + std::string("`-") + n + "`";
  for (const std::string& n : opt.get_lnames()) names += (names.empty() ? "" : ", ") + std::string("`--") + n + "`";
  return names;
}

// What the option takes: nothing for a flag, else CLI11's type name
// ("INT in [0 - 1024]", "{bash}", "PATH", ...).
std::string ValueText(const CLI::Option& opt) {
  if (opt.get_items_expected_max() == 0) return "flag";
  std::string type = opt.get_type_name();
  if (type.empty()) type = "VALUE";
  return "`" + type + "`";
}

std::string Usage(const std::string& program, CLI::App& sub) {
  std::string usage = program + " " + sub.get_name();
  for (const CLI::Option* opt : sub.get_options()) {
    if (!IsPositional(*opt)) continue;
    std::string name = opt->get_name();
    for (char& c : name) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    if (opt->get_items_expected_max() > 1) name += "...";
    usage += opt->get_required() ? " " + name : " [" + name + "]";
  }
  return usage + " [OPTIONS]";
}

// GitHub's anchor of a heading "`cleggtune tune`": lower case, spaces to
// hyphens, punctuation other than - and _ dropped.
std::string Anchor(const std::string& heading) {
  std::string out;
  for (char c : heading) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (std::isalnum(u) || c == '-' || c == '_') {
      out += static_cast<char>(std::tolower(u));
    } else if (c == ' ') {
      out += '-';
    }
  }
  return out;
}

}  // namespace

std::string MarkdownCommandReference(CLI::App& app, const std::string& program) {
  std::vector<CLI::App*> subs = app.get_subcommands([](CLI::App*) { return true; });
  std::ostringstream s;
  s << kReferenceBegin << "\n\n";
  s << "| command | what it does |\n|---|---|\n";
  for (CLI::App* sub : subs) {
    const std::string heading = "`" + program + " " + sub->get_name() + "`";
    s << "| [" << heading << "](#" << Anchor(heading) << ") | " << Cell(sub->get_description()) << " |\n";
  }
  for (CLI::App* sub : subs) {
    s << "\n### `" << program << " " << sub->get_name() << "`\n\n";
    s << Cell(sub->get_description()) << "\n\n";
    s << "Usage: `" << Usage(program, *sub) << "`\n\n";
    s << "| argument or option | takes | meaning |\n|---|---|---|\n";
    for (const CLI::Option* opt : sub->get_options()) {
      if (opt->get_name() == "--help") continue;  // every command has it
      const std::string names = IsPositional(*opt) ? "`" + opt->get_name() + "`" : OptionNames(*opt);
      std::string meaning = opt->get_description();
      if (opt->get_required() && !IsPositional(*opt)) meaning += " (required)";
      s << "| " << names << " | " << Cell(ValueText(*opt)) << " | " << Cell(meaning) << " |\n";
    }
  }
  s << "\n" << kReferenceEnd << "\n";
  return s.str();
}

}  // namespace cleggtune::cli
