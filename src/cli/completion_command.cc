// cleggtune completion bash [--output FILE]
//
// Prints (or writes, atomically) the bash completion script generated from
// this binary's own commands and options (cli/completion.h). The build runs
// it once to install share/bash-completion/completions/cleggtune.
#include <iostream>
#include <memory>
#include <string>

#include "cleggtune/common/atomic_file.h"
#include "cli/command.h"
#include "cli/completion.h"

namespace {

struct CompletionArgs {
  std::string shell;
  std::string output;
};

cleggtune::cli::Action SetUpCompletion(CLI::App& app) {
  auto args = std::make_shared<CompletionArgs>();
  CLI::App* sub = app.add_subcommand(
      "completion", "Print the shell completion script (generated from this binary's commands and options)");
  sub->add_option("shell", args->shell, "The shell")->required()->check(CLI::IsMember({"bash"}));
  sub->add_option("--output", args->output, "Write the script to this file (atomically) instead of stdout")
      ->check(cleggtune::cli::NonEmptyPath());
  CLI::App* root = &app;  // the whole command line, complete once every command is registered
  return [args, root] {
    const std::string script = cleggtune::cli::BashCompletionScript(*root);
    if (args->output.empty()) {
      std::cout << script;
    } else {
      cleggtune::WriteFileAtomic(args->output, script);
    }
    return 0;
  };
}

}  // namespace

CLEGGTUNE_REGISTER_COMMAND(completion, SetUpCompletion);
