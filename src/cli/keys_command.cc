// cleggtune keys [SECTION] [--markdown]
//
// Every key of every config file, from the structs' one declaration
// (schema/schema.h): type, default, unit, allowed values and a one-line doc.
// docs/keys.md is this command's --markdown output (a test fails when they
// drift).
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cleggtune/study/study_config.h"
#include "cleggtune/control/controller.h"
#include "cleggtune/report/reproduce_config.h"
#include "cleggtune/tuning/recipe.h"
#include "cli/command.h"
#include "cli/key_reference.h"

namespace cleggtune::cli {
namespace {

struct KeysArgs {
  std::string section;
  bool markdown = false;
};

std::string Cell(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

std::string MarkdownTable(const std::vector<KeyDoc>& rows) {
  std::ostringstream md;
  md << "| key | type | default | unit | allowed | meaning |\n|---|---|---|---|---|---|\n";
  for (const KeyDoc& r : rows) {
    md << "| `" << r.path << "` | " << Cell(r.type) << " | " << (r.default_value.empty() ? "" : "`" + Cell(r.default_value) + "`")
       << " | " << Cell(r.unit) << " | " << Cell(r.allowed) << " | " << Cell(r.doc) << " |\n";
  }
  return md.str();
}

std::string TextTable(const std::vector<KeyDoc>& rows) {
  std::ostringstream out;
  for (const KeyDoc& r : rows) {
    out << r.path << "  (" << r.type;
    if (!r.unit.empty()) out << ", " << r.unit;
    out << ")";
    if (!r.default_value.empty()) out << "  default " << r.default_value;
    if (!r.allowed.empty()) out << "  allowed " << r.allowed;
    out << "\n    " << r.doc << "\n";
  }
  return out.str();
}

int RunKeys(const KeysArgs& args) {
  const std::vector<KeySection> sections = KeyReference();
  std::vector<std::string> names;
  for (const KeySection& s : sections) names.push_back(s.name);
  bool found = args.section.empty();
  std::ostringstream out;
  if (args.markdown && args.section.empty()) out << KeyReferencePreamble();
  for (const KeySection& s : sections) {
    if (!args.section.empty() && s.name != args.section) continue;
    found = true;
    if (args.markdown) {
      out << "## " << s.title << " (`" << s.name << "`)\n\n" << s.intro << "\n\n" << MarkdownTable(s.rows);
      if (!s.outro.empty()) out << "\n" << s.outro << "\n";
      out << "\n";
    } else {
      out << "== " << s.title << " (" << s.name << ") ==\n" << s.intro << "\n\n" << TextTable(s.rows) << "\n";
    }
  }
  if (!found) {
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
    throw std::invalid_argument("keys: unknown section '" + args.section + "'" + SuggestionFor(args.section, names) +
                                "; sections: " + list);
  }
  std::cout << out.str();
  return 0;
}

}  // namespace
}  // namespace cleggtune::cli

CLEGGTUNE_REGISTER_COMMAND(keys, [](CLI::App& app) -> cleggtune::cli::Action {
  auto args = std::make_shared<cleggtune::cli::KeysArgs>();
  CLI::App* sub = app.add_subcommand(
      "keys", "Print every config key (study, controllers, recipe, reproduce, identify, excite) with its type, "
              "default, unit, allowed values and meaning");
  sub->add_option("section", args->section, "One section only (study, controllers, recipe, tuning_study, reproduce, ...)");
  sub->add_flag("--markdown", args->markdown, "Markdown tables (docs/keys.md is this output)");
  return [args] { return cleggtune::cli::RunKeys(*args); };
});
