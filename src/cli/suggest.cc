#include "cli/suggest.h"

#include <cctype>
#include <vector>

#include "cleggtune/common/did_you_mean.h"

namespace cleggtune::cli {
namespace {

// "--name" and "-n" for each option of `app` (and --help, which CLI11 adds).
std::vector<std::string> OptionWords(CLI::App& app) {
  std::vector<std::string> words;
  for (const CLI::Option* opt : app.get_options()) {
    for (const std::string& n : opt->get_lnames()) words.push_back("--" + n);
    for (const std::string& n : opt->get_snames()) words.push_back("-" + n);
  }
  return words;
}

std::string Join(const std::vector<std::string>& words) {
  std::string out;
  for (const std::string& w : words) out += (out.empty() ? "" : ", ") + w;
  return out;
}

bool LooksLikeOption(const std::string& word) {
  // "-" alone is a value (stdin); "-1" and "-.5" are negative numbers.
  if (word.size() < 2 || word[0] != '-') return false;
  const char c = word[1] == '-' && word.size() > 2 ? word[2] : word[1];
  return !(std::isdigit(static_cast<unsigned char>(c)) || c == '.');
}

// The option's name without an attached value: "--out=dir" -> "--out",
// "-j4" -> "-j".
std::string OptionName(const std::string& word) {
  if (word.rfind("--", 0) == 0) return word.substr(0, word.find('='));
  return word.substr(0, 2);
}

}  // namespace

std::string UnknownWordMessage(CLI::App& app, int argc, const char* const* argv) {
  std::vector<std::string> commands;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    commands.push_back(sub->get_name());
  CLI::App* command = nullptr;
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word == "--") break;
    if (!command) {
      if (LooksLikeOption(word)) {
        if (app.get_option_no_throw(OptionName(word)) == nullptr) {
          const std::vector<std::string> options = OptionWords(app);
          return "unknown option '" + word + "'" + DidYouMean(OptionName(word), options) +
                 "; give a command first (" + Join(commands) + "), or see cleggtune --help";
        }
        continue;
      }
      for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
        if (sub->check_name(word)) command = sub;
      if (!command)
        return "unknown command '" + word + "'" + DidYouMean(word, commands) + "; the commands are " +
               Join(commands);
      continue;
    }
    if (!LooksLikeOption(word)) continue;
    const std::string name = OptionName(word);
    if (command->get_option_no_throw(name) != nullptr) continue;
    const std::vector<std::string> options = OptionWords(*command);
    const std::string guess = DidYouMean(name, options);
    return "unknown option '" + name + "' for '" + command->get_name() + "'" + guess +
           (guess.empty() ? "; its options are " + Join(options) : std::string());
  }
  return "";
}

}  // namespace cleggtune::cli
