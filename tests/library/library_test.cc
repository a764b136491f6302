// Tests of the grade-change library (library/library.h, library/build.h): the index (parse,
// write, errors naming file and entry, validation against the folder), the job files of a job
// array, merging results, and a real job through the optimizer.

#include "library/library.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "charts/sequence.h"
#include "base/text.h"
#include "base/file.h"
#include "charts/xml.h"
#include "library/build.h"

namespace gradeflow::library {
namespace {

namespace fs = std::filesystem;

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& e : v) s += e + "\n";
  return s;
}

fs::path TempDir(const std::string& name) {
  fs::path p = fs::temp_directory_path() / ("gradeflow-library-test-" + name + "-" +
                                             std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

void WriteText(const fs::path& p, const std::string& text) {
  std::ofstream o(p);
  o << text;
}

Entry MakeEntry(const std::string& from, const std::string& to, double cost) {
  Entry e;
  e.from = from;
  e.to = to;
  e.file = from + "-" + to + ".xml";
  e.parameterization = "pwl-4-fixed";
  e.status = "converged";
  e.cost = cost;
  e.horizon = 50;
  e.terminal_residual = {{"x1", 1e-9}, {"x2", -2e-9}, {"x3", 0}, {"x4", 3e-10}};
  e.max_residual = 2e-9;
  e.problem_hash = "0123456789abcdef";
  e.made = "2026-12-13T03:00:00Z";
  e.plant = "quadtank";
  e.plant_config = "thesis-ch3";
  e.dcs = "quadtank";
  e.optimizer_version = "gradeflow-optimizer 0.1.0";
  e.solve_seconds = 0.25;
  return e;
}

/// A small but real chart of a pair (no optimizer needed).
std::string ChartXml(const std::string& from, const std::string& to) {
  charts::Sequence s;
  s.plant = "quadtank";
  s.from_grade = from;
  s.to_grade = to;
  s.horizon = 10;
  charts::ControlTrack c;
  c.name = "u1";
  c.tag = "LC2.ff";
  c.segments = {{0, 10, 2.8, 2.6, 1}};
  s.controls = {c};
  std::vector<charts::Problem> problems;
  auto def = charts::SequenceToChartDef(s, {}, &problems);
  EXPECT_TRUE(def);
  return charts::WriteChartXml(*def);
}

TEST(LibraryIndex, WriteThenLoadGivesTheSameIndex) {
  const fs::path dir = TempDir("roundtrip");
  Index idx;
  idx.plant = "quadtank";
  idx.plant_config = "thesis-ch3";
  idx.dcs = "quadtank";
  Upsert(&idx, MakeEntry("B", "C", 0.86));
  Upsert(&idx, MakeEntry("A", "B", 1.21));
  Upsert(&idx, MakeEntry("A", "B", 1.2148));  // replaces
  ASSERT_EQ(idx.entries.size(), 2u);
  EXPECT_EQ(idx.entries[0].id(), "A-B");  // sorted
  EXPECT_EQ(idx.entries[0].cost, 1.2148);
  std::string error;
  ASSERT_TRUE(WriteIndex(dir.string(), idx, &error)) << error;
  Index back;
  std::vector<std::string> errors;
  ASSERT_TRUE(LoadIndex(dir.string(), &back, &errors)) << Join(errors);
  EXPECT_TRUE(back == idx);
  ASSERT_TRUE(back.Find("B", "C"));
  EXPECT_EQ(back.Find("B", "C")->terminal_residual[1].second, -2e-9);
  EXPECT_EQ(back.Find("C", "A"), nullptr);
  EXPECT_FALSE(fs::exists(dir / "index.json.tmp"));
  const std::string text = ListText(back);
  EXPECT_NE(text.find("A-B      A-B.xml      pwl-4-fixed          1.214800"), std::string::npos) << text;
  fs::remove_all(dir);
}

TEST(LibraryIndex, ErrorsNameTheFileAndTheEntry) {
  Index idx;
  std::vector<std::string> errors;
  EXPECT_FALSE(LoadIndex("no/such/folder", &idx, &errors));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0], "no/such/folder/index.json: cannot read the library index: no such file or directory");

  errors.clear();
  EXPECT_FALSE(ParseIndex("{", "i.json", &idx, &errors));
  EXPECT_EQ(Join(errors), "i.json: not valid JSON\n");

  const std::string bad = R"({"format": 2, "plant": "quadtank", "extra": 1, "entries": [
    {"from": "A", "to": "B", "file": "A-B.xml", "parameterization": "pwl-4-fixed", "status": "converged",
     "cost": "1.2", "horizon": 50, "problem_hash": "x"},
    {"from": "A", "to": "B", "file": "../A-B.xml", "parameterization": "p", "status": "s",
     "cost": 1, "horizon": -1, "problem_hash": "y", "colour": "red"},
    {"from": "C", "to": "C", "file": "C-C.xml", "parameterization": "p", "status": "s", "cost": 1,
     "horizon": 1, "terminal_residual": {"x1": "big"}},
    3]})";
  errors.clear();
  idx.plant = "unchanged";
  EXPECT_FALSE(ParseIndex(bad, "lib/index.json", &idx, &errors));
  EXPECT_EQ(idx.plant, "unchanged");  // nothing written on failure
  const std::string all = Join(errors);
  for (const char* want : {
           "lib/index.json: unknown key \"extra\"",
           "lib/index.json: format 2 is not supported (this version reads format 1)",
           "lib/index.json: entries[0] (A-B): \"cost\" must be a number",
           "lib/index.json: entries[1] (A-B): unknown key \"colour\"",
           "lib/index.json: entries[1] (A-B): \"file\" must be a file name inside the library folder, not \"../A-B.xml\"",
           "lib/index.json: entries[1] (A-B): \"horizon\" must be > 0",
           "lib/index.json: entries[1] (A-B): a second entry for A-B",
           "lib/index.json: entries[2] (C-C): \"problem_hash\" is missing",
           "lib/index.json: entries[2] (C-C): \"terminal_residual\".x1 must be a number",
           "lib/index.json: entries[2] (C-C): from and to are the same grade",
           "lib/index.json: entries[3]: must be an object"})
    EXPECT_NE(all.find(want), std::string::npos) << want << "\nin:\n" << all;
}

TEST(LibraryIndex, ValidateChecksTheFolderAgainstTheIndex) {
  const fs::path dir = TempDir("validate");
  Index idx;
  idx.plant = "quadtank";
  Upsert(&idx, MakeEntry("A", "B", 1.2));
  Upsert(&idx, MakeEntry("B", "A", 1.3));
  WriteText(dir / "A-B.xml", ChartXml("A", "B"));
  WriteText(dir / "B-A.xml", ChartXml("B", "A"));
  EXPECT_EQ(Join(ValidateLibrary(dir.string(), idx)), "");

  WriteText(dir / "B-A.xml", ChartXml("C", "A"));  // the wrong chart under this name
  WriteText(dir / "A-C.xml", ChartXml("A", "C"));  // not in the index
  WriteText(dir / "notes.xml", "<x/>");            // not a pair's file: ignored
  fs::remove(dir / "A-B.xml");
  const std::string all = Join(ValidateLibrary(dir.string(), idx));
  EXPECT_NE(all.find((dir / "A-B.xml").string() + ": entry A-B: the chart does not load"), std::string::npos) << all;
  EXPECT_NE(all.find((dir / "B-A.xml").string() + ": entry B-A: the chart's <metadata> does not say <grades from=\"B\" to=\"A\"/>"),
            std::string::npos) << all;
  EXPECT_NE(all.find((dir / "A-C.xml").string() + ": not in the index"), std::string::npos) << all;
  EXPECT_EQ(all.find("notes.xml"), std::string::npos) << all;
  fs::remove_all(dir);
}

// ---- Jobs ------------------------------------------------------------------------------------

BuildSpec ThesisSpec() {
  BuildSpec spec;
  spec.base.plant = "quadtank";
  spec.base.config = "thesis-ch3";
  spec.base.default_control.order = 1;
  spec.base.default_control.segments = 4;
  spec.base.default_control.times = optimizer::Times::kFixed;
  spec.grades = {"A", "B", "C"};
  spec.horizons = {{{"A", "B"}, 50}, {{"B", "C"}, 100}, {{"C", "A"}, 70}};
  spec.horizon = 80;
  return spec;
}

TEST(LibraryJobs, PlanEveryOrderedPair) {
  std::vector<Job> jobs;
  std::string error;
  ASSERT_TRUE(PlanJobs(ThesisSpec(), &jobs, &error)) << error;
  ASSERT_EQ(jobs.size(), 6u);
  std::vector<std::string> ids;
  std::set<std::string> hashes;
  for (const auto& j : jobs) {
    ids.push_back(j.id() + "@" + std::to_string(static_cast<int>(j.problem.horizon)));
    hashes.insert(j.hash);
    EXPECT_EQ(j.hash, optimizer::ProblemHash(j.problem));
    EXPECT_EQ(j.dcs, "quadtank");
  }
  EXPECT_EQ(ids, (std::vector<std::string>{"A-B@50", "A-C@80", "B-A@80", "B-C@100", "C-A@70", "C-B@80"}));
  EXPECT_EQ(hashes.size(), 6u);
  EXPECT_EQ(ParameterizationName(jobs[0].problem), "pwl-4-fixed");

  // The same spec plans the same hashes; a changed field changes them.
  std::vector<Job> again;
  ASSERT_TRUE(PlanJobs(ThesisSpec(), &again, &error));
  EXPECT_EQ(again[3].hash, jobs[3].hash);
  BuildSpec other = ThesisSpec();
  other.base.default_control.segments = 2;
  ASSERT_TRUE(PlanJobs(other, &again, &error));
  EXPECT_NE(again[3].hash, jobs[3].hash);

  BuildSpec bad = ThesisSpec();
  bad.grades = {"A", "Z"};
  EXPECT_FALSE(PlanJobs(bad, &jobs, &error));
  EXPECT_NE(error.find("unknown grade 'Z' of plant quadtank"), std::string::npos) << error;
  bad = ThesisSpec();
  bad.horizon = 0;
  EXPECT_FALSE(PlanJobs(bad, &jobs, &error));
  EXPECT_EQ(error, "no horizon for A-C (give --horizon or an entry in --horizons)");
}

TEST(LibraryJobs, HorizonsFile) {
  const fs::path dir = TempDir("horizons");
  WriteText(dir / "h.json", R"({"A-B": 50, "B-C": 100, "default": 70, "_note": "thesis"})");
  BuildSpec spec;
  std::string error;
  ASSERT_TRUE(LoadHorizons((dir / "h.json").string(), &spec, &error)) << error;
  EXPECT_EQ(spec.horizon, 70);
  ASSERT_EQ(spec.horizons.size(), 2u);
  EXPECT_EQ(spec.horizons[1].first.second, "C");
  WriteText(dir / "bad.json", R"({"A_B": 50})");
  EXPECT_FALSE(LoadHorizons((dir / "bad.json").string(), &spec, &error));
  EXPECT_NE(error.find("\"A_B\" is not a grade pair FROM-TO"), std::string::npos) << error;
  WriteText(dir / "neg.json", R"({"A-B": -5})");
  EXPECT_FALSE(LoadHorizons((dir / "neg.json").string(), &spec, &error));
  EXPECT_NE(error.find("\"A-B\" must be a horizon in seconds"), std::string::npos) << error;
  fs::remove_all(dir);
}

TEST(LibraryJobs, JobFilesRoundTripAndRefuseEdits) {
  const fs::path dir = TempDir("jobs");
  std::vector<Job> jobs;
  std::string error;
  ASSERT_TRUE(PlanJobs(ThesisSpec(), &jobs, &error)) << error;
  ASSERT_TRUE(EmitJobs(jobs, dir.string(), &error)) << error;
  for (int k = 0; k < 6; ++k) {
    Job j;
    ASSERT_TRUE(ReadJobFile(ArrayJobPath(dir.string(), k), &j, &error)) << error;
    EXPECT_EQ(j.hash, jobs[static_cast<std::size_t>(k)].hash);
    EXPECT_EQ(j.id(), jobs[static_cast<std::size_t>(k)].id());
  }
  std::string list;
  ASSERT_TRUE(ReadTextFile((dir / "jobs.json").string(), &list));
  EXPECT_NE(list.find("\"count\": 6"), std::string::npos);
  // An edited problem no longer matches its hash.
  std::string text;
  ASSERT_TRUE(ReadTextFile(ArrayJobPath(dir.string(), 0), &text));
  const auto at = text.find("\"horizon\": 50");
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, 13, "\"horizon\": 55");
  WriteText(dir / "job-0.json", text);
  Job j;
  EXPECT_FALSE(ReadJobFile(ArrayJobPath(dir.string(), 0), &j, &error));
  EXPECT_NE(error.find("the problem's hash is"), std::string::npos) << error;
  EXPECT_FALSE(ReadJobFile((dir / "jobs.json").string(), &j, &error));
  EXPECT_NE(error.find("not a library job file"), std::string::npos) << error;
  fs::remove_all(dir);
}

void WriteResult(const fs::path& jobs, const Entry& e) {
  fs::create_directories(jobs / "results");
  const std::string base = e.id() + "." + e.problem_hash + "-" + e.made.substr(11, 2);
  WriteText(jobs / "results" / (base + ".xml"), ChartXml(e.from, e.to));
  Index one;
  one.entries = {e};
  nlohmann::ordered_json j;
  j["kind"] = "gradeflow-library-result";
  j["format"] = 1;
  j["chart"] = base + ".xml";
  j["entry"] = IndexToJson(one)["entries"][0];
  WriteText(jobs / "results" / (base + ".json"), j.dump(2));
}

TEST(LibraryJobs, MergeFoldsResultsIntoTheIndex) {
  const fs::path jobs = TempDir("merge-jobs"), lib = TempDir("merge-lib");
  fs::remove_all(lib);
  std::vector<std::string> merged, errors;
  EXPECT_FALSE(MergeResults(jobs.string(), lib.string(), &merged, &errors));
  EXPECT_NE(Join(errors).find("no results folder"), std::string::npos);

  Entry ab = MakeEntry("A", "B", 1.2148);
  Entry ab_old = MakeEntry("A", "B", 9.9);
  ab_old.made = "2026-12-13T01:00:00Z";
  WriteResult(jobs, ab_old);
  WriteResult(jobs, ab);
  WriteResult(jobs, MakeEntry("C", "A", 0.5));
  errors.clear();
  ASSERT_TRUE(MergeResults(jobs.string(), lib.string(), &merged, &errors)) << Join(errors);
  EXPECT_EQ(merged, (std::vector<std::string>{"A-B", "C-A"}));
  Index idx;
  ASSERT_TRUE(LoadIndex(lib.string(), &idx, &errors)) << Join(errors);
  EXPECT_EQ(idx.plant, "quadtank");
  ASSERT_EQ(idx.entries.size(), 2u);
  EXPECT_EQ(idx.Find("A", "B")->cost, 1.2148);  // the latest result wins
  EXPECT_EQ(Join(ValidateLibrary(lib.string(), idx)), "");

  // Results of another plant are refused and leave the library as it was.
  Entry heli = MakeEntry("B", "C", 1);
  heli.plant = "helicopter";
  WriteResult(jobs, heli);
  merged.clear();
  errors.clear();
  EXPECT_FALSE(MergeResults(jobs.string(), lib.string(), &merged, &errors));
  EXPECT_NE(Join(errors).find("a result for plant helicopter, but the library at"), std::string::npos) << Join(errors);
  Index same;
  ASSERT_TRUE(LoadIndex(lib.string(), &same, &errors));
  EXPECT_TRUE(same == idx);
  fs::remove_all(jobs);
  fs::remove_all(lib);
}

// ---- A real job: the optimizer, the sequence, the chart --------------------------------------

TEST(LibraryBuild, BuildsAPairAndIsIdempotent) {
  const fs::path lib = TempDir("build");
  BuildSpec spec = ThesisSpec();
  spec.grades = {"A", "B"};
  spec.horizons = {{{"A", "B"}, 50}, {{"B", "A"}, 50}};
  std::vector<Job> jobs;
  std::string error;
  ASSERT_TRUE(PlanJobs(spec, &jobs, &error)) << error;
  jobs.resize(1);  // A-B only: PWL-4, equal segments, tf = 50 s
  BuildReport report;
  ASSERT_TRUE(Build(jobs, lib.string(), 1, false, &report)) << Join(report.messages);
  EXPECT_EQ(report.computed, std::vector<std::string>{"A-B"});
  Index idx;
  std::vector<std::string> errors;
  ASSERT_TRUE(LoadIndex(lib.string(), &idx, &errors)) << Join(errors);
  const Entry* e = idx.Find("A", "B");
  ASSERT_TRUE(e);
  EXPECT_NEAR(e->cost, 1.2148, 2e-4);  // thesis Table 3.3, PWL-4
  EXPECT_LT(e->max_residual, 1e-6);
  EXPECT_EQ(e->status, "converged");
  EXPECT_EQ(e->problem_hash, jobs[0].hash);
  EXPECT_EQ(Join(ValidateLibrary(lib.string(), idx)), "");
  std::string xml;
  ASSERT_TRUE(ReadTextFile((lib / "A-B.xml").string(), &xml));
  EXPECT_NE(xml.find("<parameterization>pwl-4-fixed</parameterization>"), std::string::npos);

  // Again: nothing is recomputed, the file is untouched.
  const auto when = fs::last_write_time(lib / "A-B.xml");
  BuildReport again;
  ASSERT_TRUE(Build(jobs, lib.string(), 2, false, &again)) << Join(again.messages);
  EXPECT_EQ(again.unchanged, std::vector<std::string>{"A-B"});
  EXPECT_TRUE(again.computed.empty());
  EXPECT_EQ(fs::last_write_time(lib / "A-B.xml"), when);
  fs::remove_all(lib);
}

}  // namespace
}  // namespace gradeflow::library
