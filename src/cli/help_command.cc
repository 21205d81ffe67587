// cleggtune help [COMMAND] [--markdown]
//
// Prints the help of the program or of one command (what `--help` prints),
// or with --markdown the command reference that docs/cli.md carries between
// its markers (cli/cli_reference.h).
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include "cli/cli_reference.h"
#include "cli/command.h"
#include "cli/suggest.h"

namespace {

struct HelpArgs {
  std::string command;
  bool markdown = false;
};

cleggtune::cli::Action SetUpHelp(CLI::App& app) {
  auto args = std::make_shared<HelpArgs>();
  CLI::App* sub = app.add_subcommand("help", "Print the help of the program or of one command; --markdown: the "
                                             "command reference of docs/cli.md");
  sub->add_option("command", args->command, "The command whose options to print");
  sub->add_flag("--markdown", args->markdown, "Print every command and option as Markdown (docs/cli.md's reference)");
  CLI::App* root = &app;
  return [args, root] {
    if (args->markdown) {
      if (!args->command.empty()) throw std::invalid_argument("help: --markdown documents every command; leave out '" + args->command + "'");
      std::cout << cleggtune::cli::MarkdownCommandReference(*root);
      return 0;
    }
    if (args->command.empty()) {
      std::cout << root->help();
      return 0;
    }
    for (CLI::App* sub : root->get_subcommands([](CLI::App*) { return true; })) {
      if (sub->get_name() == args->command) {
        std::cout << sub->help();
        return 0;
      }
    }
    const char* words[] = {"cleggtune", args->command.c_str()};
    std::string message = cleggtune::cli::UnknownWordMessage(*root, 2, words);
    if (message.empty()) message = "unknown command '" + args->command + "'";
    throw std::invalid_argument("help: " + message);
  };
}

}  // namespace

CLEGGTUNE_REGISTER_COMMAND(help, SetUpHelp);
