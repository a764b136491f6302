// gradeflow import plcopen / export plcopen (docs/interop.md).

#include "cli/interop.h"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "charts/plcopen.h"
#include "base/text.h"
#include "base/file.h"
#include "charts/xml.h"
#include "cli/headless.h"

namespace gradeflow::cli {
namespace {

bool ReadFile(const std::string& path, std::string* text, std::ostream& err) {
  std::string why;
  if (!ReadTextFile(path, text, &why)) {
    err << path << ": " << why << "\n";
    return false;
  }
  return true;
}

bool WriteFile(const std::string& path, const std::string& text, std::ostream& err) {
  if (std::string why; !WriteFileAtomically(path, text, &why)) {
    err << why << "\n";
    return false;
  }
  return true;
}

void Print(const std::vector<charts::Problem>& problems, std::ostream& err) {
  for (const auto& p : problems) err << p.ToString() << "\n";
}

int Import(const InteropArgs& a, std::ostream& out, std::ostream& err) {
  std::string xml;
  if (!ReadFile(a.input, &xml, err)) return kExitInvalidInput;
  charts::plcopen::ImportOptions o;
  o.file = a.input;
  o.pou = a.pou;
  o.partial = a.partial;
  std::vector<charts::Problem> problems;
  auto imported = charts::plcopen::ImportTc6(xml, o, &problems);
  Print(problems, err);
  if (!imported) {
    int n = 0;
    for (const auto& p : problems) n += p.severity == charts::Problem::Severity::kError;
    err << a.input << ": " << n << " error(s); nothing written\n";
    return kExitInvalidInput;
  }
  // Check every chart whole before writing any.
  std::vector<std::pair<std::string, std::string>> files;  // path, text
  bool bad = false;
  for (const auto& c : *imported) {
    const std::string path =
        a.pou.empty() ? (std::filesystem::path(a.output) / (c.pou + ".xml")).string() : a.output;
    const std::string text = charts::WriteChartXml(c.chart);
    std::vector<charts::Problem> built;
    charts::ChartBuilder::Options bo;
    bo.file = path;
    auto chart = charts::ChartBuilder(c.chart).Build(bo, &built);
    Print(built, err);
    if (!chart) {
      err << a.input << ": POU '" << c.pou << "' does not make a valid chart\n";
      bad = true;
      continue;
    }
    std::vector<charts::Problem> reread;
    auto back = charts::ParseChartXml(text, path, &reread);
    if (!back || !(*back == c.chart))
      err << path << ": warning: the chart file does not hold everything imported from POU '"
          << c.pou << "' (the chart format cannot say it yet)\n";
    files.push_back({path, text});
    out << path << ": POU '" << c.pou << "', " << c.chart.steps.size() << " steps, "
        << c.chart.transitions.size() << " transitions, " << c.chart.named_actions.size()
        << " actions, " << c.chart.variables.size() << " variables\n";
  }
  if (bad) return kExitInvalidInput;
  if (a.pou.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(a.output, ec);
    if (ec) {
      err << a.output << ": cannot create the folder: " << ec.message() << "\n";
      return kExitInvalidInput;
    }
  }
  for (const auto& [path, text] : files)
    if (!WriteFile(path, text, err)) return kExitInvalidInput;
  return kExitOk;
}

int Export(const InteropArgs& a, std::ostream& out, std::ostream& err) {
  std::string xml;
  if (!ReadFile(a.input, &xml, err)) return kExitInvalidInput;
  std::vector<charts::Problem> problems;
  auto def = charts::ParseChartXml(xml, a.input, &problems);
  if (!def) {
    Print(problems, err);
    return kExitInvalidInput;
  }
  charts::plcopen::ExportOptions o;
  o.file = a.input;
  auto tc6 = charts::plcopen::ExportTc6(*def, o, &problems);
  Print(problems, err);
  if (!tc6) return kExitInvalidInput;
  if (!WriteFile(a.output, *tc6, err)) return kExitInvalidInput;
  out << a.output << ": chart '" << def->name << "' as a PLCopen TC6 v2.01 SFC POU\n";
  return kExitOk;
}

}  // namespace

void AddInteropCommands(CLI::App* app, InteropArgs* args) {
  args->import_cmd = app->add_subcommand("import", "Import charts from another format");
  args->import_cmd->require_subcommand(1);
  auto* ip = args->import_cmd->add_subcommand(
      "plcopen", "PLCopen TC6 XML: one chart per SFC POU (docs/interop.md)");
  ip->add_option("file", args->input, "TC6 XML file")->required()->check(CLI::ExistingFile);
  ip->add_option("--pou", args->pou, "Import only this POU; -o is then the chart file");
  ip->add_flag("--partial", args->partial,
               "Import what can be translated; the rest becomes false conditions, with warnings");
  ip->add_option("-o,--output", args->output, "Output folder (or chart file with --pou)")->required();

  args->export_cmd = app->add_subcommand("export", "Export a chart to another format");
  args->export_cmd->require_subcommand(1);
  auto* ep = args->export_cmd->add_subcommand("plcopen", "PLCopen TC6 XML v2.01 (docs/interop.md)");
  ep->add_option("chart", args->input, "Chart XML file")->required()->check(CLI::ExistingFile);
  ep->add_option("-o,--output", args->output, "TC6 XML file to write")->required();
}

bool InteropChosen(const InteropArgs& args) {
  return (args.import_cmd && *args.import_cmd) || (args.export_cmd && *args.export_cmd);
}

int InteropCommand(const InteropArgs& args, std::ostream& out, std::ostream& err) {
  if (args.import_cmd && *args.import_cmd) return Import(args, out, err);
  if (args.export_cmd && *args.export_cmd) return Export(args, out, err);
  return kExitUsage;
}

}  // namespace gradeflow::cli
