// A results directory that holds one consistent set of files.
//
//   OutputDirectory dir = OutputDirectory::Open("results/paper", "reproduce");
//   OutputDirectory::Transaction run = dir.Begin();
//   run.Write("tables.json", json);              // staged, not yet visible
//   DrawFigure({run.StagedPath("figures/fig3"), ...});   // writers that write files themselves
//   run.Commit();                                // the set appears together
//
// - One writer per directory: Open takes an advisory lock (flock on
//   DIR/.cleggtune.lock, which holds the owner's pid); a second process gets
//   a ConfigError naming the holder (exit code 2). The lock is released when
//   the OutputDirectory is destroyed or the process ends, however it ends.
// - A run's files are written into a staging directory inside DIR
//   (.staging.<pid>.<n>/); Commit moves each into place with rename(2), then
//   removes the files that the previous run listed in its manifest and this
//   run did not write (they would otherwise look current), and writes the
//   manifest (DIR/.cleggtune-manifest) last. A failure or an interruption
//   before Commit leaves the previous set untouched and removes the staging
//   directory; leftovers of a killed process (staging directories, atomic
//   temporaries of our naming) are removed by the next Open.
// - Only files cleggtune wrote are ever removed or replaced: files of the
//   manifest, and names of our own temporary patterns. A user's own files in
//   DIR are left alone, and every replaced target must be a regular file
//   (CheckReplaceable).
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace cleggtune {

class OutputDirectory {
 public:
  // Creates `dir` (and parents) if needed, takes the lock, removes stale
  // temporaries and reads the previous manifest. `command` is recorded in the
  // manifest ("simulate", "tune", ...). Throws UnsafeOutputError / ConfigError
  // (exit 2) for a path that is not a directory or a directory locked by
  // another process, std::runtime_error for I/O failures.
  static OutputDirectory Open(const std::string& dir, const std::string& command);

  OutputDirectory(OutputDirectory&&) noexcept;
  OutputDirectory& operator=(OutputDirectory&&) noexcept;
  ~OutputDirectory();

  const std::string& path() const;
  // DIR/name.
  std::string PathOf(const std::string& name) const;
  // Files (relative names) of the last committed run, from its manifest;
  // empty when there is none.
  const std::vector<std::string>& previous_files() const;
  const std::string& previous_command() const;

  // CheckReplaceable for DIR/name of each name: a workflow calls it with the
  // names it will write before it starts the work, so that a device or link
  // planted under one of them is reported at once (exit 2), not after it.
  void CheckTargets(const std::vector<std::string>& names) const;

  // Removes the previous run's files (those of its manifest, and the
  // manifest): what `tune --overwrite` does before it starts afresh.
  // Returns the names removed.
  std::vector<std::string> DiscardPrevious();

  class Transaction {
   public:
    Transaction(Transaction&&) noexcept;
    Transaction& operator=(Transaction&&) noexcept;
    ~Transaction();  // not committed: the staging directory is removed

    // Writes DIR/name's future content (atomically, into the staging area).
    // `name` may contain '/' (subdirectories are created).
    void Write(const std::string& name, const std::string& content);
    // Where a writer that creates the file itself should put DIR/name; the
    // file is part of the set once it exists at Commit. Creates parents.
    std::string StagedPath(const std::string& name);
    // Marks DIR/name as part of the set although this transaction does not
    // write it: a file written directly into DIR (e.g. evaluations appended
    // while a study runs) that the manifest must list.
    void Keep(const std::string& name);

    // Moves every staged file into place, removes the previous run's files
    // that this set does not contain, and writes the manifest. Throws
    // UnsafeOutputError when a target is not a regular file (nothing is
    // moved then), std::runtime_error for I/O failures.
    void Commit();
    bool committed() const;

   private:
    friend class OutputDirectory;
    struct State;
    explicit Transaction(std::unique_ptr<State> state);
    std::unique_ptr<State> state_;
  };

  Transaction Begin();

 private:
  struct State;
  explicit OutputDirectory(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

// The manifest's file name (hidden) and the lock's.
inline constexpr const char* kManifestFileName = ".cleggtune-manifest";
inline constexpr const char* kLockFileName = ".cleggtune.lock";

}  // namespace cleggtune
