#pragma once
/// @file
/// `gradeflow users|audit|approve` (docs/records.md): user accounts and API keys, the audit
/// trail's verification and export, and chart approvals signed by re-entering the password.

#include <CLI/CLI.hpp>
#include <ostream>
#include <string>
#include <vector>

namespace gradeflow::cli {

struct RecordsArgs {
  std::string store;          ///< --store DB
  std::string key;            ///< --key FILE (default DB + ".key")
  bool init{false};           ///< --init: a new store although its key file exists
  // users
  std::string name;           ///< user name (positional)
  std::string role;           ///< --role
  std::string password_file;  ///< --password-file F (first line)
  bool json{false};
  // users key
  std::string key_name;       ///< --name
  std::string key_id;         ///< positional id of key revoke
  // audit export
  std::string since, until;   ///< ISO 8601 UTC or Unix seconds
  std::string format{"csv"};
  std::string output;         ///< -o FILE ("" stdout)
  // approve
  std::string user;
  std::string meaning{"approved for operation"};
  std::vector<std::string> charts;
  std::string library;
  std::vector<std::string> hashes;  ///< --hash (with --revoke)
  bool list{false};
  bool revoke{false};
  std::string reason;

  // The subcommands, set by AddRecordsCommands.
  CLI::App *users{}, *users_add{}, *users_list{}, *users_passwd{}, *users_role{},
      *users_disable{}, *users_enable{}, *users_key{}, *key_add{}, *key_list{}, *key_revoke{},
      *audit{}, *audit_verify{}, *audit_export{}, *approve{};
};

/// Adds `users` (add, list, passwd, role, disable, enable, key add|list|revoke), `audit`
/// (verify, export) and `approve` to the program.
void AddRecordsCommands(CLI::App* app, RecordsArgs* args);

/// Runs the parsed subcommand. @returns its exit code — 0 ok, 1 refused, broken or invalid
/// input, 2 usage, 3 the store cannot be opened or written — or -1 when none of these ran.
int RecordsCommand(const RecordsArgs& args, std::ostream& out, std::ostream& err);

}  // namespace gradeflow::cli
