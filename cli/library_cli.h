#pragma once
/// @file
/// `gradeflow library build|merge|list` (docs/library.md): build a plant's grade-change library
/// through the optimizer (in threads, or as one job per pair for a scheduler's job array), fold
/// finished jobs into the index, and show the index.

#include <CLI/CLI.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace gradeflow::cli {

struct LibraryArgs {
  // build
  std::string plant{"quadtank"};
  std::string config;
  std::string dcs;
  std::string grades;           ///< "A,B,C"; empty: every grade of the plant
  std::optional<double> horizon;
  std::string horizons;         ///< JSON file {"A-B": 50, ..., "default": 70}
  std::string control{"pwl"};   ///< pwl | pwc
  int segments{4};
  bool free_times{false};
  bool fixed_times{false};
  std::string problem;          ///< a problem JSON file: the template of every pair
  int jobs{1};                  ///< -j N
  std::string dir;              ///< the library folder; default library/<plant>
  bool force{false};
  double start_tolerance{0.01};
  std::string emit_jobs;        ///< write one job file per pair here, compute nothing
  std::string job;              ///< run this job file (or, with --array, this folder's task)
  bool array{false};            ///< take the task from SLURM_ARRAY_TASK_ID
  // merge
  std::string jobs_dir;
  // list
  bool json{false};
  bool check{false};
};

/// Adds `library` with its subcommands `build`, `merge` and `list` to the program.
/// @returns the `library` subcommand.
CLI::App* AddLibraryCommand(CLI::App* app, LibraryArgs* args);

/// Runs the parsed `library` subcommand. @returns the exit code (0 ok, 1 invalid input or a
/// failed pair, 2 usage).
int LibraryCommand(const CLI::App& library, const LibraryArgs& args, std::ostream& out,
                   std::ostream& err);

}  // namespace gradeflow::cli
