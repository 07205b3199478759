// `roterr sweep`: many runs of one diagram over axes of settings, on
// threads, MPI ranks or shards, with per-run measures, a summary, the worst
// runs re-run with full logs, and figures.

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "roterr/framework/csv_writer.h"
#include "roterr/framework/parallel_for.h"
#include "roterr/framework/parameters.h"
#include "roterr/sweep/sweep_runner.h"
#include "roterr/sweep/sweep_spec.h"
#include "roterr/version.h"
#include "roterr/tools/cli_common.h"
#include "roterr/tools/commands.h"
#include "roterr/tools/plot_runner.h"
#include "roterr/tools/sweep_mpi.h"
#include "roterr/tools/sweep_progress.h"
#include "roterr/tools/sweep_results.h"

namespace roterr::cli {
namespace {

namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

constexpr const char* kPartial = "sweep.partial.csv";
constexpr const char* kResultFormat = "roterr-sweep-result";

std::atomic<bool> g_stop{false};
extern "C" void OnSweepInterrupt(int) {
  g_stop = true;
  // A second Ctrl-C ends the program at once (the main handler's way).
  struct sigaction action = {};
  action.sa_handler = SIG_DFL;
  sigaction(SIGINT, &action, nullptr);
}

// While a sweep runs, the first Ctrl-C (or SIGTERM) asks the threads to
// finish their current run; the handlers are restored afterwards.
class InterruptScope {
 public:
  InterruptScope() {
    for (int i = 0; i < 2; ++i) {
      struct sigaction action = {};
      action.sa_handler = OnSweepInterrupt;
      sigemptyset(&action.sa_mask);
      sigaction(kSignals[i], nullptr, &old_[i]);
      if (old_[i].sa_handler != SIG_IGN) sigaction(kSignals[i], &action, nullptr);
    }
  }
  ~InterruptScope() {
    for (int i = 0; i < 2; ++i) sigaction(kSignals[i], &old_[i], nullptr);
  }

 private:
  static constexpr int kSignals[2] = {SIGINT, SIGTERM};
  struct sigaction old_[2] = {};
};

// ------------------------------------------------------------------ options

struct SweepOptions {
  std::string file, out;
  std::vector<std::string> sets;
  int jobs = 0;
  std::string group_by;
  bool resume = false;
  std::string shard;
  int64_t only = 0;
  bool only_given = false;
  int64_t limit = 0;  // 0: every run (--limit itself is at least 1)
  int worst = 5;
  bool no_plot = false;
  bool fresh_builds = false;
  std::string progress = "auto";
};

struct MergeOptions {
  std::vector<std::string> dirs;
  std::string out;
  std::string group_by;
  int worst = 5;
  bool no_plot = false;
};

std::vector<DiagramOverride> ParseSets(const std::vector<std::string>& sets) {
  std::vector<DiagramOverride> o;
  for (const std::string& s : sets) o.push_back(DiagramOverride::Parse(s));
  return o;
}

// "K/N" with 1 <= K <= N.
std::pair<int, int> ParseShard(const std::string& s) {
  const size_t slash = s.find('/');
  if (slash == std::string::npos)
    throw InputError("--shard: '" + s + "' is not K/N (for example 1/4)");
  const int64_t k = ParseWholeNumber(s.substr(0, slash), "--shard " + s + ": K", 1, 1 << 20);
  const int64_t n = ParseWholeNumber(s.substr(slash + 1), "--shard " + s + ": N", 1, 1 << 20);
  if (k > n) throw InputError("--shard " + s + ": needs 1 <= K <= N");
  return {static_cast<int>(k), static_cast<int>(n)};
}

uint64_t Fnv1a(const std::string& s, uint64_t h = 1469598103934665603ull) {
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

// Identifies a sweep: its file, its base and the --sets (not the folder).
std::string SweepId(const SweepSpec& spec, const std::vector<std::string>& sets) {
  uint64_t h = Fnv1a(spec.base_text);
  for (size_t b = 1; b < spec.base_texts.size(); ++b) h = Fnv1a(spec.base_texts[b], h);
  h = Fnv1a(spec.text, h);
  for (const std::string& x : sets) h = Fnv1a(x + "\n", h);
  char b[24];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

ojson ResolvedAxes(const SweepSpec& spec) {
  ojson axes = ojson::array();
  for (const SweepAxis& a : spec.axes) {
    ojson j;
    j["where"] = a.where;
    j["paths"] = a.paths;
    j["kind"] = a.kind;
    j["columns"] = a.columns;
    j["count"] = a.size();
    j["values"] = a.cells;
    axes.push_back(j);
  }
  return axes;
}

// The plugins a sweep.json records, by name, version and content hash
// (not path: shards may run on machines that keep the file elsewhere).
std::string PluginIdentity(const ojson& sweep_json) {
  std::string id;
  if (!sweep_json.contains("plugins") || !sweep_json["plugins"].is_array()) return "no plugins";
  for (const ojson& p : sweep_json["plugins"]) {
    if (!p.is_object()) continue;
    id += (id.empty() ? "" : ", ") + p.value("name", std::string("?")) + " " +
          p.value("version", std::string("?")) + " " + p.value("content_hash", std::string("?"));
  }
  return id.empty() ? "no plugins" : id;
}

void WriteResultJson(const std::string& dir, ojson j) {
  WriteFileAtomically(dir + "/sweep.json", j.dump(2) + "\n");
}

void SweepOnRank(const SweepOptions& o, int rank, int ranks);

void Sweep(const SweepOptions& o) {
  int rank = 0;
  const int ranks = MpiStart(&rank);
  struct MpiGuard {
    ~MpiGuard() { MpiStop(); }
  } mpi_guard;
  try {
    SweepOnRank(o, rank, ranks);
  } catch (const ExitWith&) {
    throw;
  } catch (const std::exception& e) {
    // Any rank's error, before or during the runs, ends every rank with
    // its message (the others would wait for this one forever).
    MpiAbortOnError(e);
    throw;
  }
}

void SweepOnRank(const SweepOptions& o, int rank, int ranks) {
  if (ranks > 1 && (!o.shard.empty() || o.only_given))
    throw InputError("--shard and --only are for runs without mpirun");

  const SweepSpec spec = LoadSweepFile(o.file, ParseSets(o.sets));
  const SweepRunner runner(spec, o.fresh_builds);
  const int jobs = o.jobs > 0 ? o.jobs : CoreCount();

  if (o.only_given) {
    if (o.only >= spec.num_runs)
      throw InputError("--only " + std::to_string(o.only) + ": the sweep has runs 0 to " +
                       std::to_string(spec.num_runs - 1));
    CheckWritableFolder(o.out);
    const std::string dir = o.out + "/run" + std::to_string(o.only);
    const RunMeasures m = runner.RunLogged(o.only, dir);
    spdlog::info("run {}: {}; wrote log.csv and measures.json in {}", o.only,
                 m.diverged ? "diverged: " + m.diverged_reason
                 : m.converged ? "converged at " + FormatNumber(m.settling_time_s) + " s"
                               : std::string("did not converge"),
                 dir);
    return;
  }

  int shard_k = 0, shard_n = 1;
  if (!o.shard.empty()) {
    const auto [k, n] = ParseShard(o.shard);
    shard_k = k - 1;
    shard_n = n;
  }
  int64_t num_runs = spec.num_runs;
  if (o.limit > 0) num_runs = std::min(num_runs, o.limit);
  std::vector<int64_t> indices = ShardIndices(num_runs, shard_k, shard_n);
  const std::string id = SweepId(spec, o.sets);
  const std::string header = runner.HeaderLine();

  if (rank != 0) {
    // Rank 0 sends the runs to do (after --resume, those not yet done).
    g_stop = false;
    MpiSweepEnd end;
    {
      InterruptScope interrupts;
      end = RunOverRanks(runner, {}, jobs, &g_stop, nullptr);
    }
    if (end.interrupted) throw ExitWith{130};  // rank 0 says what was kept
    return;
  }

  // The folder: fresh, or resumed from its partial rows.
  const std::string partial = o.out + "/" + kPartial;
  std::map<int64_t, std::string> lines;
  if (o.resume) {
    if (!fs::exists(partial)) {
      if (fs::exists(o.out + "/sweep.json") && fs::exists(o.out + "/sweep.csv"))
        throw InputError("--resume: " + o.out + " holds a complete sweep (sweep.json); nothing "
                         "to resume");
      throw InputError("--resume: " + partial + " does not exist; start without --resume");
    }
    std::ifstream idf(o.out + "/sweep.id");
    std::string old_id;
    std::getline(idf, old_id);
    if (old_id != id + " " + std::to_string(num_runs) + " " + o.shard)
      throw InputError("--resume: " + o.out + " holds another sweep (a different sweep file, "
                       "base, --set, --limit or --shard); start it in a new folder");
    const SweepRowCheck check{&spec, num_runs};
    SweepTable t = ReadSweepTable(partial, true, &check);
    if (t.header != header)
      throw InputError("--resume: " + partial + " has other columns than this sweep");
    lines = std::move(t.lines);
    // Rewrite it without a torn last line.
    std::string text = header;
    for (const auto& [i, l] : lines) text += l;
    WriteFileAtomically(partial, text);
  } else {
    EnsureDirectory(o.out);
  }
  std::error_code ec;
  fs::remove(o.out + "/sweep.json", ec);  // its presence means complete
  OutputFolder folder(o.out, "roterr sweep " + o.file);
  if (!o.resume) {
    fs::remove(o.out + "/sweep.csv", ec);
    ClearSweepOutputs(o.out);  // an earlier sweep's worst runs and figures
    WriteFileAtomically(partial, header);
    WriteFileAtomically(o.out + "/sweep.id",
                        id + " " + std::to_string(num_runs) + " " + o.shard + "\n");
  }
  std::vector<int64_t> todo;
  for (int64_t i : indices)
    if (!lines.count(i)) todo.push_back(i);
  if (o.resume)
    spdlog::info("resuming: {} of {} runs done, {} to go", indices.size() - todo.size(),
                 indices.size(), todo.size());
  // Never more threads than runs: what sweep.json records is what ran.
  const int threads = static_cast<int>(
      std::min<int64_t>(jobs, std::max<int64_t>(1, static_cast<int64_t>(todo.size()))));

  std::FILE* out = std::fopen(partial.c_str(), "ab");
  if (out == nullptr) throw std::runtime_error("cannot append to " + partial);
  SweepProgress progress(static_cast<int64_t>(indices.size()),
                    static_cast<int64_t>(indices.size() - todo.size()), o.progress);
  auto on_line = [&](int64_t i, const std::string& line) {
    if (std::fputs(line.c_str(), out) < 0 || std::fflush(out) != 0)
      throw std::runtime_error("cannot write " + partial + " (disk full?)");
    lines[i] = line;
    progress.Add();
  };
  const auto t0 = Clock::now();
  g_stop = false;
  MpiSweepEnd mpi_end;
  {
    InterruptScope interrupts;
    if (ranks > 1) {
      mpi_end = RunOverRanks(runner, todo, threads, &g_stop, on_line);
    } else {
      RunParallel(runner, todo, threads, &g_stop,
                  [&](int64_t i, const RunMeasures& m) { on_line(i, runner.RowLine(i, m)); });
    }
  }
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  progress.Finish();
  if (std::fclose(out) != 0)
    throw std::runtime_error("cannot write " + partial + ": " + std::strerror(errno));
  const int64_t ran = static_cast<int64_t>(todo.size()) -
                      static_cast<int64_t>(indices.size() - lines.size());
  if (g_stop) {
    const std::string who =
        mpi_end.stopped_rank > 0
            ? " (rank " + std::to_string(mpi_end.stopped_rank) + " had a signal; every rank stopped)"
            : "";
    spdlog::warn("interrupted{}: {} of {} runs done, kept in {}; continue with the same command "
                 "and --resume",
                 who, lines.size(), indices.size(), partial);
    throw ExitWith{130};
  }

  // Complete: sweep.csv sorted by run index, then the rest, sweep.json last.
  SweepTable table;
  table.path = o.out + "/sweep.csv";
  table.header = header;
  table.lines = lines;
  std::string text = header;
  for (const auto& [i, l] : lines) text += l;
  WriteFileAtomically(o.out + "/sweep.csv", text);
  // The partial rows stay until sweep.json is written: a failure in what
  // follows (a full disk while re-running the worst runs) leaves a folder
  // that --resume finishes without running the rows again.
  std::vector<std::string> written = {"sweep.csv (" + std::to_string(lines.size()) + " runs)"};
  const bool shard = !o.shard.empty();
  if (!shard)
    FinalizeSweepFolder(o.out, table, &runner, o.group_by, o.worst, !o.no_plot, o.file, num_runs,
             &written);

  const double steps = static_cast<double>(ran) * static_cast<double>(runner.steps_per_run());
  const int cores_used = std::min(threads, CoreCount()) * ranks;
  ojson j;
  j["format"] = kResultFormat;
  j["roterr_version"] = ROTERR_VERSION;
  j["git_revision"] = ROTERR_GIT_REVISION;
  j["machine"] = CpuModelName();
  j["sweep_file"] = fs::absolute(o.file).lexically_normal().string();
  j["sweep_id"] = id;
  j["plugins"] = ojson::parse(PluginsJsonText());
  j["sets"] = o.sets;
  j["base_file"] = spec.base_file;
  if (spec.base_files.size() > 1) j["base_files"] = spec.base_files;
  j["description"] = spec.description;
  j["combine"] = spec.combine;
  j["measures"] = {{"position_tolerance_m", spec.measures.position_tolerance_m},
                   {"tilt_tolerance_deg", spec.measures.tilt_tolerance_deg},
                   {"bound_m", spec.measures.bound_m},
                   {"startup_s", spec.measures.startup_s},
                   {"tube_m", spec.measures.tube_m}};
  j["group_by"] = o.group_by;
  j["num_runs"] = num_runs;
  j["runs_in_file"] = lines.size();
  j["shard"] = shard ? o.shard : "";
  j["processes"] = ranks;
  j["threads_per_process"] = threads;
  j["runs_this_time"] = ran;
  j["wall_time_s"] = wall;
  j["runs_per_s"] = wall > 0 ? ran / wall : 0.0;
  j["steps_per_s"] = wall > 0 ? steps / wall : 0.0;
  j["steps_per_s_per_core"] = wall > 0 ? steps / wall / cores_used : 0.0;
  j["axes"] = ResolvedAxes(spec);
  // The axes whose values each need a diagram build of their own (per
  // thread); every other value is set on a clone of a build's context.
  j["axes_that_rebuild"] = runner.rebuild_paths();
  j["fresh_builds"] = o.fresh_builds;
  WriteResultJson(o.out, j);
  fs::remove(partial, ec);
  fs::remove(o.out + "/sweep.id", ec);
  folder.MarkComplete();
  written.push_back("sweep.json");
  spdlog::info("{} runs in {:.1f} s on {} process(es) x {} thread(s): {:.0f} runs/s, {:.3g} "
               "steps/s ({:.3g} per core)",
               ran, wall, ranks, threads, ran / std::max(wall, 1e-9), steps / std::max(wall, 1e-9),
               steps / std::max(wall, 1e-9) / cores_used);
  spdlog::info("wrote {} in {}", JoinNames(written), o.out);
}

void Merge(const MergeOptions& o) {
  if (o.dirs.empty()) throw InputError("sweep merge: name the shard folders");
  SweepTable all;
  all.path = o.out + "/sweep.csv";
  ojson first;
  std::set<std::string> shards;
  std::unique_ptr<SweepSpec> spec;
  std::unique_ptr<SweepRunner> runner;
  SweepRowCheck check;
  for (const std::string& dir : o.dirs) {
    const std::string jpath = dir + "/sweep.json";
    std::ifstream in(jpath);
    if (!in)
      throw InputError(dir + ": no sweep.json (not a finished sweep or shard folder)");
    ojson j;
    try {
      j = ojson::parse(in);
    } catch (const std::exception& e) {
      throw InputError(jpath + ": not JSON: " + e.what());
    }
    if (!j.is_object() || j.value("format", "") != kResultFormat)
      throw InputError(jpath + ": not a sweep result (format " + kResultFormat + ")");
    if (first.is_null()) {
      first = j;
    } else if (j["sweep_id"] != first["sweep_id"] || j["num_runs"] != first["num_runs"]) {
      throw InputError(dir + ": another sweep than " + o.dirs[0] +
                       " (a different sweep file, base, --set or --limit)");
    }
    // Shards run with other plugins (or other builds of one) ran other
    // code under the same type names: their rows do not belong together.
    if (PluginIdentity(j) != PluginIdentity(first))
      throw InputError(dir + ": ran with other plugins than " + o.dirs[0] + " (" +
                       PluginIdentity(j) + " against " + PluginIdentity(first) +
                       "); run every shard with the same --plugin files");
    for (const char* key : {"sweep_id", "sweep_file", "sets", "shard"})
      if (!j.contains(key))
        throw InputError(jpath + ": no \"" + std::string(key) +
                         "\" (not written by roterr sweep, or edited)");
    if (!j["shard"].is_string() || !j["num_runs"].is_number_integer() ||
        j["num_runs"].get<int64_t>() < 1)
      throw InputError(jpath + ": \"shard\" must be a string and \"num_runs\" a count");
    const std::string shard = j["shard"].get<std::string>();
    if (!shard.empty() && !shards.insert(shard).second)
      throw InputError(dir + ": shard " + shard + " given twice");
    if (check.num_runs == 0) {
      // The rows are checked against the sweep file where the shards found
      // it: each row's axis values must be the ones it gives that run.
      check.num_runs = j["num_runs"].get<int64_t>();
      const std::string file = j["sweep_file"].get<std::string>();
      try {
        const auto sets = j["sets"].get<std::vector<std::string>>();
        spec = std::make_unique<SweepSpec>(LoadSweepFile(file, ParseSets(sets)));
        if (SweepId(*spec, sets) != j["sweep_id"])
          throw InputError("it changed since the shards ran");
        runner = std::make_unique<SweepRunner>(*spec);
        check.spec = spec.get();
      } catch (const std::exception& e) {
        spdlog::warn("the sweep file {}: {}; the rows' axis values are not checked and the "
                     "worst runs not re-run{}",
                     file, e.what(),
                     PluginIdentity(j) != PluginIdentity(ojson::object())
                         ? " (the shards ran with plugins: give `sweep merge` the same --plugin)"
                         : "");
        spec.reset();
        runner.reset();
      }
    }
    SweepTable t = ReadSweepTable(dir + "/sweep.csv", false, &check);
    if (all.header.empty()) all.header = t.header;
    if (t.header != all.header) throw InputError(dir + "/sweep.csv: other columns than the rest");
    for (auto& [i, l] : t.lines)
      if (!all.lines.emplace(i, l).second)
        throw InputError(dir + "/sweep.csv: run " + std::to_string(i) + " is in two folders");
  }
  const int64_t num_runs = first["num_runs"].get<int64_t>();
  if (static_cast<int64_t>(all.lines.size()) != num_runs) {
    int64_t missing = -1;
    for (int64_t i = 0; i < num_runs; ++i)
      if (!all.lines.count(i)) {
        missing = i;
        break;
      }
    throw InputError("sweep merge: " + std::to_string(num_runs - all.lines.size()) + " of " +
                     std::to_string(num_runs) + " runs are missing (the first: run " +
                     std::to_string(missing) + "); merge every shard");
  }
  EnsureDirectory(o.out);
  std::error_code ec;
  fs::remove(o.out + "/sweep.json", ec);
  OutputFolder folder(o.out, "roterr sweep merge");
  ClearSweepOutputs(o.out);
  std::string text = all.header;
  for (const auto& [i, l] : all.lines) text += l;
  WriteFileAtomically(o.out + "/sweep.csv", text);
  std::vector<std::string> written = {"sweep.csv (" + std::to_string(num_runs) + " runs)"};
  // The worst runs need the sweep file (loaded above where it could be).
  const std::string file = first["sweep_file"].get<std::string>();
  const std::string group_by =
      o.group_by.empty() ? first.value("group_by", std::string()) : o.group_by;
  FinalizeSweepFolder(o.out, all, runner.get(), group_by, o.worst, !o.no_plot, file, num_runs,
                      &written);
  ojson j = first;
  j["shard"] = "";
  j["merged_from"] = o.dirs;
  j["runs_in_file"] = num_runs;
  j["group_by"] = group_by;
  WriteResultJson(o.out, j);
  folder.MarkComplete();
  written.push_back("sweep.json");
  spdlog::info("merged {} folders; wrote {} in {}", o.dirs.size(), JoinNames(written), o.out);
}

}  // namespace

void AddSweepCommand(CLI::App& app) {
  static SweepOptions s;
  static MergeOptions m;
  auto* cmd = app.add_subcommand(
      "sweep",
      "Run a sweep file (docs/sweeps.md): every combination of its axes, measured while it "
      "runs; writes sweep.csv, sweep.json, summary.csv/.md, the worst runs and figures");
  cmd->add_option("file", s.file, "sweep file (JSON, \"format\": \"roterr-sweep\")");
  cmd->add_option("--out", s.out, "output folder");
  cmd->add_option("--set", s.sets,
                  "override on the base diagram, after the file's \"set\": block.param=value; "
                  "repeatable")
      ->type_name("BLOCK.PARAM=VALUE");
  AddWholeNumberOption(cmd, "-j,--jobs", &s.jobs,
                       "threads (default, or 0: every core; never more than the runs)", 0,
                       kMaxJobs);
  cmd->add_option("--group-by", s.group_by,
                  "axis the summary groups by (default: metric.type when it is swept)");
  cmd->add_flag("--resume", s.resume,
                "continue an interrupted sweep in --out without repeating its finished runs");
  cmd->add_option("--shard", s.shard,
                  "run only shard K of N (every N-th chunk of 64 runs from the K-th, 1 <= K <= "
                  "N); join the folders with `roterr sweep merge`")
      ->type_name("K/N");
  AddWholeNumberOption(cmd, "--only", &s.only,
                       "run only this run index, with the base diagram's full log, into "
                       "--out/run<index>/",
                       0, std::numeric_limits<int64_t>::max(), &s.only_given)
      ->type_name("INDEX");
  AddWholeNumberOption(cmd, "--limit", &s.limit, "run only the first N runs (a quick look)", 1);
  AddWholeNumberOption(cmd, "--worst", &s.worst,
                       "re-run this many worst runs per group with full logs (default 5)", 0,
                       1000);
  cmd->add_flag("--no-plot", s.no_plot, "skip the figures");
  cmd->add_flag("--fresh-builds", s.fresh_builds,
                "load and build every run's diagram afresh instead of starting it from a clone "
                "of a build (slower; the same rows, as a check)");
  cmd->add_option("--progress", s.progress, "auto (a bar on a terminal), always, never")
      ->capture_default_str();
  auto* merge = cmd->add_subcommand(
      "merge", "Join the folders of a sharded sweep (--shard K/N) into one, as one run writes it");
  merge->add_option("dirs", m.dirs, "the shard folders")->required();
  merge->add_option("--out", m.out, "output folder")->required();
  merge->add_option("--group-by", m.group_by, "axis the summary groups by");
  AddWholeNumberOption(merge, "--worst", &m.worst,
                       "re-run this many worst runs per group (default 5)", 0, 1000);
  merge->add_flag("--no-plot", m.no_plot, "skip the figures");
  merge->callback([]() { Merge(m); });
  cmd->callback([cmd, merge]() {
    if (merge->parsed()) return;
    if (s.file.empty()) throw InputError("sweep: name the sweep file (or use `sweep merge`)");
    if (s.out.empty()) throw InputError("sweep: --out is required");
    if (s.progress != "auto" && s.progress != "always" && s.progress != "never")
      throw InputError("--progress: '" + s.progress + "' is not one of: auto, always, never");
    (void)cmd;
    Sweep(s);
  });
}

}  // namespace roterr::cli
