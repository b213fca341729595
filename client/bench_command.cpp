#include "client/bench_command.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <regex>
#include <sstream>

#include "dem/benchmark_law.h"
#include "dem/io/liggghts_data.h"
#include "dem/simulation.h"
#include "fmt/format.h"
#include "spdlog/spdlog.h"

#ifndef CROSSCUT_DATA_DIR
#define CROSSCUT_DATA_DIR "data"
#endif
#ifndef CROSSCUT_BENCH_DIR
#define CROSSCUT_BENCH_DIR "bench"
#endif

namespace crosscut {
namespace {

// The paper's law on the same particles, at the time step it needs.
constexpr const char* kPaperLaw =
    "normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=0.5) "
    "rolling=rolling_epsd(mu_r=0.3) body=gravity";

struct RunResult {
  std::string engine;
  double seconds = 0.0;
  double particle_steps_per_s = 0.0;
  double contacts_per_particle = 0.0;
  double peak_rss_mb = 0.0;
  int64_t particles = 0;
  double time_step = 0.0;
  int64_t builds = 0;        // neighbour-list builds in the timed steps (crosscut)
  double build_share = 0.0;  // fraction of the timed wall time spent in them
  std::string trajectory;
};

std::string DataFile(const std::string& problem) {
  return std::string(CROSSCUT_DATA_DIR) + "/data.init" + problem;
}

absl::Status VerifyChecksum(const std::string& problem) {
  std::ifstream sums(std::string(CROSSCUT_DATA_DIR) + "/data.sha256");
  std::string hash, name;
  while (sums >> hash >> name) {
    if (name != "data.init" + problem) continue;
    absl::StatusOr<std::string> actual = dem::FileSha256(DataFile(problem));
    if (!actual.ok()) return actual.status();
    if (*actual != hash) {
      return absl::DataLossError(fmt::format("{}: sha256 {} differs from the reference {}",
                                             DataFile(problem), *actual, hash));
    }
    return absl::OkStatus();
  }
  return absl::NotFoundError(fmt::format("data.sha256 lists no data.init{}", problem));
}

// Runs argv, returns its stdout and peak RSS (MB) from the kernel's rusage.
std::string RunProcess(const std::vector<std::string>& argv, const std::string& workdir,
                       double* peak_rss_mb, int* exit_code) {
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) return "";
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(pipe_fds[1], STDOUT_FILENO);
    close(pipe_fds[0]);
    close(pipe_fds[1]);
    if (!workdir.empty() && chdir(workdir.c_str()) != 0) _exit(127);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execvp(args[0], args.data());
    _exit(127);
  }
  close(pipe_fds[1]);
  std::string output;
  char buffer[4096];
  ssize_t got;
  while ((got = read(pipe_fds[0], buffer, sizeof buffer)) > 0) output.append(buffer, got);
  close(pipe_fds[0]);
  int status = 0;
  struct rusage usage {};
  wait4(pid, &status, 0, &usage);
  *peak_rss_mb = usage.ru_maxrss / 1024.0;
  *exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  return output;
}

bool HaveProgram(const std::string& name) {
  return std::system(("command -v " + name + " >/dev/null 2>&1").c_str()) == 0;
}

std::optional<RunResult> RunLiggghts(const BenchOptions& o, const std::string& scratch) {
  const std::string deck = std::string(CROSSCUT_BENCH_DIR) + "/liggghts/in.bench" + o.problem;
  std::vector<std::string> argv;
  if (o.threads > 1) {
    argv = {"mpirun", "--allow-run-as-root", "--bind-to", "core", "-np", std::to_string(o.threads)};
  }
  const std::string data = DataFile(o.problem);
  for (const std::string& a : std::vector<std::string>{"liggghts", "-log", "none", "-in", deck, "-var", "datafile", data}) {
    argv.push_back(a);
  }
  double rss = 0.0;
  int code = 0;
  const std::string out = RunProcess(argv, scratch, &rss, &code);
  const size_t timed = out.find("BENCH_TIMED_BEGIN");
  std::smatch m;
  const std::string tail = timed == std::string::npos ? "" : out.substr(timed);
  if (code != 0 || !std::regex_search(tail, m, std::regex(R"(Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms)"))) {
    spdlog::warn("liggghts run failed (exit {}); its output ends: {}", code,
                 out.substr(out.size() > 600 ? out.size() - 600 : 0));
    return std::nullopt;
  }
  RunResult r;
  r.engine = "liggghts";
  r.contacts_per_particle = std::nan("");  // not measured in the timed run (see docs)
  r.builds = -1;
  r.build_share = std::nan("");
  r.seconds = std::stod(m[1]);
  r.particles = std::stoll(m[4]);
  r.particle_steps_per_s = r.particles * std::stod(m[3]) / r.seconds;
  r.time_step = 1e-5;
  // mpirun's rusage covers its children: peak of the largest rank, as the shared README.
  r.peak_rss_mb = rss;
  std::istringstream lines(tail);
  std::string line, ke;
  while (std::getline(lines, line)) {
    std::istringstream w(line);
    long step;
    long atoms;
    double k;
    if (w >> step >> atoms >> k) ke += fmt::format("{:.3g} ", k);
  }
  r.trajectory = "KE " + ke;
  return r;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

int RunBenchChild(const BenchOptions& o) {
  spdlog::set_level(spdlog::level::warn);
  absl::StatusOr<dem::LiggghtsData> data = dem::ReadLiggghtsData(DataFile(o.problem));
  if (!data.ok()) {
    std::cerr << data.status().message() << "\n";
    return 2;
  }
  dem::SimulationConfig config;
  config.materials = {{"grain", 2830.0, 1e7, 0.3}};
  const bool paper = o.model == "paper";
  config.model = *dem::ParseModelSpec(dem::kLiggghtsBenchmarkLaw);
  const double ly = data->box_max.y();
  config.walls = {dem::MakePlane("x0", dem::Vec3(0, 0, 0), dem::Vec3::UnitX(), 0),
                  dem::MakePlane("x1", dem::Vec3(0.3, 0, 0), -dem::Vec3::UnitX(), 0),
                  dem::MakePlane("y0", dem::Vec3(0, 0, 0), dem::Vec3::UnitY(), 0),
                  dem::MakePlane("y1", dem::Vec3(0, ly, 0), -dem::Vec3::UnitY(), 0),
                  dem::MakePlane("z0", dem::Vec3(0, 0, 0), dem::Vec3::UnitZ(), 0)};
  config.time_step = 1e-5;
  config.skin = 1.25e-3;
  config.threads = o.threads;
  absl::StatusOr<std::unique_ptr<dem::Simulation>> sim = dem::Simulation::Create(config, data->particles);
  if (!sim.ok()) {
    std::cerr << sim.status().message() << "\n";
    return 2;
  }
  if (absl::Status st = (*sim)->Run(o.settle_steps); !st.ok()) {
    std::cerr << st.message() << "\n";
    return 3;
  }
  if (paper) {
    // The paper's law takes over the settled state (same particles, same moment of the
    // collapse) at the time step it needs; contact histories start afresh.
    std::vector<dem::ParticleInit> state;
    const dem::ParticleStore& p = (*sim)->particles();
    for (uint32_t k : p.IndexOfId()) {
      dem::ParticleInit init;
      init.position = p.position[k];
      init.velocity = p.velocity[k];
      init.angular_velocity = p.angular_velocity[k];
      init.radius = p.radius[k];
      init.size_group = p.size_group[k];
      state.push_back(init);
    }
    config.model = *dem::ParseModelSpec(kPaperLaw);
    config.time_step = 0.0;
    sim = dem::Simulation::Create(config, state);
    if (!sim.ok()) {
      std::cerr << sim.status().message() << "\n";
      return 2;
    }
  }
  dem::Simulation& s = **sim;
  const int64_t sample = std::max<int64_t>(1, o.timed_steps / 10);
  const int64_t builds_before = s.neighbour_builds();
  const double build_seconds_before = s.neighbour_build_seconds();
  std::string z_line = "Z", ke_line = "KE";
  double z_sum = 0.0;
  int z_count = 0;
  auto sample_state = [&] {
    const double z = 2.0 * s.contacts().particle_particle / double(s.particles().size());
    z_sum += z;
    ++z_count;
    z_line += fmt::format(" {:.2f}", z);
    ke_line += fmt::format(" {:.3g}", s.Energies().translational);
  };
  sample_state();
  double seconds = 0.0;
  for (int64_t done = 0; done < o.timed_steps; done += sample) {
    const auto start = std::chrono::steady_clock::now();
    if (absl::Status st = s.Run(std::min(sample, o.timed_steps - done)); !st.ok()) {
      std::cerr << st.message() << "\n";
      return 3;
    }
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    sample_state();  // outside the timed region, as LIGGGHTS' thermo output is negligible
  }
  std::cout << fmt::format(
                   "{{\"seconds\": {}, \"particles\": {}, \"steps\": {}, \"time_step\": {}, "
                   "\"contacts_per_particle\": {}, \"builds\": {}, \"build_seconds\": {}, \"trajectory\": \"{} | {}\"}}",
                   seconds, s.particles().size(), o.timed_steps, s.time_step().time_step,
                   z_sum / z_count, s.neighbour_builds() - builds_before,
                   s.neighbour_build_seconds() - build_seconds_before, z_line, ke_line)
            << std::endl;
  return 0;
}

// One timed crosscut run of a benchmark problem, as a child process (its peak memory is
// its own); nullopt after logging why when it failed.
std::optional<RunResult> RunCrosscutChild(const std::string& self_path, const std::string& problem,
                                          int threads, const std::string& model,
                                          int64_t settle_steps, int64_t timed_steps) {
  double rss = 0.0;
  int code = 0;
  const std::string out = RunProcess(
      {self_path, "bench-child", "--problem", problem, "--threads", std::to_string(threads),
       "--model", model, "--settle-steps", std::to_string(settle_steps), "--timed-steps",
       std::to_string(timed_steps)},
      "", &rss, &code);
  std::smatch m;
  if (code != 0 || !std::regex_search(out, m, std::regex(R"(\"seconds\": ([^,]+), \"particles\": (\d+), \"steps\": (\d+), \"time_step\": ([^,]+), \"contacts_per_particle\": ([^,]+), \"builds\": (\d+), \"build_seconds\": ([^,]+), \"trajectory\": \"([^\"]*)\")"))) {
    spdlog::error("crosscut bench run failed (exit {}): {}", code, out);
    return std::nullopt;
  }
  RunResult r;
  r.engine = model == "paper" ? "crosscut-paper-model" : "crosscut";
  r.seconds = std::stod(m[1]);
  r.particles = std::stoll(m[2]);
  r.particle_steps_per_s = r.particles * std::stod(m[3]) / r.seconds;
  r.time_step = std::stod(m[4]);
  r.contacts_per_particle = std::stod(m[5]);
  r.peak_rss_mb = rss;
  r.builds = std::stoll(m[6]);
  r.build_share = std::stod(m[7]) / r.seconds;
  r.trajectory = m[8];
  return r;
}

// The smoke cutter run (issue: at most 10 s on one core), timed as whole child
// processes: set-up, feed, cut, drain and tallies, as CI pays for them.
int RunCutterSmokeBench(const BenchOptions& o, const std::string& self_path) {
  constexpr double kBudgetSeconds = 10.0;
  // The budget was set on the machine of docs/performance.md, whose kernel ran bench20k at
  // 1 thread at 8.17e6 particle-steps/s (median of 3): a machine half as fast is held to
  // twice the budget. The probe is bench20k at its default steps, on one thread.
  constexpr double kReferenceSpeed = 8.17e6;
  spdlog::info("bench cutter-smoke: this machine's bench20k speed at 1 thread first");
  const std::optional<RunResult> probe = RunCrosscutChild(
      self_path, "20k", 1, "bench", BenchOptions().settle_steps, BenchOptions().timed_steps);
  if (!probe) return 1;
  const double scale = kReferenceSpeed / probe->particle_steps_per_s;
  Table table;
  table.columns = {"run", "seed", "threads", "wall_s", "simulated_s", "steps", "particles_inserted",
                   "peak_particles", "mass_balance_ok", "peak_rss_mb"};
  std::vector<double> walls;
  for (int run = 1; run <= o.runs; ++run) {
    spdlog::info("bench cutter-smoke run {}/{}: {} thread(s)", run, o.runs, o.threads);
    double rss = 0.0;
    int code = 0;
    const auto start = std::chrono::steady_clock::now();
    const std::string out = RunProcess({self_path, "--log-level", "warn", "sim", "cutter", "--scale", "smoke",
                                        "--threads", std::to_string(o.threads), "--seed", std::to_string(run),
                                        "--format", "json"},
                                       "", &rss, &code);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::smatch balance, simulated, steps, inserted, peak;
    if (code != 0 || !std::regex_search(out, balance, std::regex(R"("mass_balance_ok": (true|false))")) ||
        !std::regex_search(out, simulated, std::regex(R"("simulated_time_s": ([^,\n]+))")) ||
        !std::regex_search(out, steps, std::regex(R"("steps": (\d+))")) ||
        !std::regex_search(out, inserted, std::regex(R"("particles_inserted": (\d+))")) ||
        !std::regex_search(out, peak, std::regex(R"("peak_particles": (\d+))"))) {
      spdlog::error("cutter smoke run failed (exit {}): {}", code, out);
      return 1;
    }
    walls.push_back(wall);
    table.rows.push_back({int64_t{run}, int64_t{run}, int64_t{o.threads}, wall, std::stod(simulated[1]),
                          std::stoll(steps[1]), std::stoll(inserted[1]), std::stoll(peak[1]),
                          balance[1] == "true", rss});
  }
  table.Print(std::cout, o.format);
  if (o.format == Format::kTable) {
    const double best = *std::min_element(walls.begin(), walls.end());
    const double median = Median(walls);
    std::cout << fmt::format(
        "cutter smoke, {} thread(s): best {:.2f} s, median {:.2f} s per run\n"
        "this machine: bench20k at 1 thread {:.3g} particle-steps/s, {:.2f} x the reference "
        "machine's {:.3g}\n"
        "budget {:.0f} s on one core of the reference machine = {:.1f} s here: {}\n",
        o.threads, best, median, probe->particle_steps_per_s, 1.0 / scale, kReferenceSpeed,
        kBudgetSeconds, kBudgetSeconds * scale,
        median <= kBudgetSeconds * scale ? "met" : "NOT met");
  }
  return 0;
}

int RunBench(const BenchOptions& o, const std::string& self_path) {
  if (o.problem == "cutter-smoke") return RunCutterSmokeBench(o, self_path);
  if (o.problem != "20k" && o.problem != "80k") {
    std::cerr << "bench: --problem=" << o.problem << " must be one of 20k, 80k, cutter-smoke\n";
    return 2;
  }
  if (absl::Status s = VerifyChecksum(o.problem); !s.ok()) {
    std::cerr << "bench: " << s.message() << "\n";
    return 2;
  }
  const bool with_liggghts = o.liggghts != "off" && HaveProgram("liggghts") &&
                             (o.threads == 1 || HaveProgram("mpirun"));
  if (o.liggghts == "auto" && !with_liggghts) {
    spdlog::info("LIGGGHTS not installed (Debian package liggghts): crosscut alone");
  }
  const std::filesystem::path scratch = std::filesystem::temp_directory_path() / fmt::format("crosscut-bench-{}", getpid());
  std::filesystem::create_directories(scratch);
  std::vector<RunResult> results;
  auto run_crosscut = [&](const std::string& model, int64_t timed) {
    return RunCrosscutChild(self_path, o.problem, o.threads, model, o.settle_steps, timed);
  };
  for (int run = 1; run <= o.runs; ++run) {
    spdlog::info("bench {} run {}/{}: crosscut, {} thread(s)", o.problem, run, o.runs, o.threads);
    if (auto r = run_crosscut(o.model, o.timed_steps)) results.push_back(*r); else return 1;
    if (with_liggghts) {
      spdlog::info("bench {} run {}/{}: LIGGGHTS, {} rank(s)", o.problem, run, o.runs, o.threads);
      if (auto r = RunLiggghts(o, scratch.string())) results.push_back(*r);
    }
  }
  if (o.model == "bench") {
    spdlog::info("bench {}: the paper's model from the same state at t = {} s (one run, 5000 timed steps)",
                 o.problem, o.settle_steps * 1e-5);
    if (auto r = run_crosscut("paper", std::min<int64_t>(o.timed_steps, 5000))) results.push_back(*r);
  }
  std::filesystem::remove_all(scratch);

  Table table;
  table.columns = {"engine", "run", "threads", "time_step_s", "seconds", "particle_steps_per_s",
                   "contacts_per_particle", "neighbour_builds", "build_share", "peak_rss_mb"};
  std::map<std::string, std::vector<double>> speeds;
  std::map<std::string, int64_t> run_of;
  for (const RunResult& r : results) {
    const Cell builds = r.builds < 0 ? Cell(std::string("-")) : Cell(r.builds);
    table.rows.push_back({r.engine, ++run_of[r.engine], int64_t{o.threads}, r.time_step, r.seconds,
                          r.particle_steps_per_s, r.contacts_per_particle, builds, r.build_share,
                          r.peak_rss_mb});
    speeds[r.engine].push_back(r.particle_steps_per_s);
  }
  table.Print(std::cout, o.format);
  if (o.format == Format::kTable) {
    for (const RunResult& r : results) {
      if (o.trajectory) std::cout << fmt::format("trajectory {} (every {} timed steps): {}\n", r.engine, std::max<int64_t>(1, o.timed_steps / 10), r.trajectory);
    }
    for (const auto& [engine, v] : speeds) {
      std::cout << fmt::format("{}: best {:.3e}, median {:.3e} particle-steps/s\n", engine,
                               *std::max_element(v.begin(), v.end()), Median(v));
    }
    if (speeds.count("liggghts") && speeds.count("crosscut")) {
      const auto& a = speeds["crosscut"];
      const auto& b = speeds["liggghts"];
      std::cout << fmt::format("ratio crosscut/LIGGGHTS at {} thread(s) on bench{}: best {:.2f}, median {:.2f}\n",
                               o.threads, o.problem,
                               *std::max_element(a.begin(), a.end()) / *std::max_element(b.begin(), b.end()),
                               Median(a) / Median(b));
    }
  }
  return 0;
}

}  // namespace crosscut
