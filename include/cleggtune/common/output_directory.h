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
// - One kind of workflow per directory: the manifest records the command that
//   wrote the set, and Open refuses (ConfigError, exit 2) a directory whose set
//   another command wrote (a `tune` directory under `simulate --out`), unless
//   OpenOptions::overwrite (the CLI's --overwrite). Nothing is touched then.
// - Nothing is written or removed through a link below DIR: DIR itself may be
//   a symbolic link (results are often linked to a bigger disk), but every
//   component below it is opened with O_NOFOLLOW relative to a descriptor of
//   DIR (openat/mkdirat/renameat/unlinkat); a link, FIFO or device under a
//   name of the set (DIR/figures, DIR/SMC.csv, DIR/.cleggtune-manifest) is an
//   UnsafeOutputError (exit 2) raised before anything moves. A manifest line
//   that names a path outside DIR (absolute, "..", or through a link) is
//   ignored: never removed, never listed again.
// - A commit is all or nothing, by a write-ahead journal. A run's files are
//   written into a staging directory inside DIR (.staging.<pid>.<n>/, so the
//   same file system). Commit checks every target first (components real
//   directories on DIR's file system, targets absent or regular, the manifest
//   regular), stages the new manifest, and writes DIR/.cleggtune-journal
//   atomically and fsynced: the list of files to move in, the old files to
//   remove, and the manifest last. Then it performs the list, keeping each
//   replaced or removed old file in a backup directory
//   (.staging.<pid>.<n>.previous/) until the end. If a step fails, the steps
//   done are undone in reverse and the journal removed: the old set is whole.
//   If the process dies after the journal was written (SIGKILL, power cut,
//   or an undo that fails too), the next Open rolls the journal forward: each
//   listed file still in staging is moved in, each listed old file removed,
//   the manifest written, so the directory holds the new set whole. Each step
//   is a rename(2) or unlink(2) that is done or not, and whether it is done is
//   visible (the staged file is gone), so rolling forward is idempotent. A
//   journal without its end line was never acted on and is removed. The
//   visible files stay plain files at their names (results/ is committed to
//   git): no links, no versioned subdirectories.
// - Leftovers of a killed process (staging and backup directories, atomic
//   temporaries of our naming) are removed by the next Open, after the
//   journal, if any, was rolled forward.
// - Only files cleggtune wrote are ever removed or replaced: files of the
//   manifest, and names of our own temporary patterns. A user's own files in
//   DIR are left alone.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace cleggtune {

class OutputDirectory {
 public:
  // Creates `dir` (and parents) if needed, takes the lock, completes a
  // journal left by a killed commit, reads the previous manifest, and removes
  // stale temporaries. `command` is recorded in the manifest ("simulate",
  // "tune", ...). Throws UnsafeOutputError / ConfigError (exit 2) for a path
  // that is not a directory, a directory locked by another process, a
  // manifest or journal that is not a regular file, or (without
  // options.overwrite) a set another command wrote; std::runtime_error for
  // I/O failures.
  struct OpenOptions {
    // Accept a directory whose set another command wrote: its files are
    // replaced by this run's set (those it does not write are removed).
    bool overwrite = false;
  };
  static OutputDirectory Open(const std::string& dir, const std::string& command, OpenOptions options);
  static OutputDirectory Open(const std::string& dir, const std::string& command) {
    return Open(dir, command, OpenOptions{});
  }

  // What `command --overwrite` would discard in `dir`, for the CLI to say
  // before it starts: "" when `dir` holds no set of another command, else a
  // sentence naming the owner and its files. Reads the manifest only (no
  // lock; nothing is changed).
  static std::string OverwriteNote(const std::string& dir, const std::string& command);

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

  // For each name: every component below DIR absent or a real directory, the
  // last absent or a regular file (UnsafeOutputError otherwise). A workflow
  // calls it with the names it will write before it starts the work, so that
  // a device or link planted under one of them is reported at once (exit 2),
  // not after it.
  void CheckTargets(const std::vector<std::string>& names) const;

  // Removes the previous run's files (those of its manifest, and the
  // manifest; never through a link): what `tune --overwrite` does before it
  // starts afresh. Returns the names removed.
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
    // that this set does not contain, and writes the manifest, all or
    // nothing (see the journal above). Throws UnsafeOutputError when a
    // target or a component is not what it must be (nothing is moved then),
    // std::runtime_error for I/O failures (the previous set is whole then, or
    // the journal is left for the next Open to complete, which the message
    // says).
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

// The manifest's file name (hidden), the lock's and the commit journal's.
inline constexpr const char* kManifestFileName = ".cleggtune-manifest";
inline constexpr const char* kLockFileName = ".cleggtune.lock";
inline constexpr const char* kJournalFileName = ".cleggtune-journal";

namespace internal {
// Test seam: when set, called before each rename or removal a commit makes
// after its journal is written, with the step's index (0, 1, ...). A hook
// that throws makes that step fail as an I/O error would (the commit is
// undone); one that kills the process leaves the journal for the next Open.
// Not thread-safe; for tests only.
void SetCommitStepHook(std::function<void(int step)> hook);
}  // namespace internal

}  // namespace cleggtune
