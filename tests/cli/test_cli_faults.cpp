// Faults during `dd_opt simulate`: runs killed with SIGKILL at random moments and inside the
// atomic writes of its files, and runs whose writes fail (disk full, output folder made
// read-only). After every kill each output file is either absent or complete, and `--resume`
// ends with outputs bit-identical to an uninterrupted run's (timings aside); after a failed
// write the run exits 1 naming the file and the system's reason, the last checkpoint is intact,
// and a resume finishes identically.
//
// The scene is the demo bunny (5K tets, DOT, 6 frames with OBJ and VTU outputs): its frame files
// are a few MB, so a kill timed on the creation of a ".tmp" file lands inside the write.
#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/inotify.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <linux/capability.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kFrames = 6;
const fs::path kScene = fs::path(DD_OPT_PROJECT_DATA_DIR).parent_path() / "scenes" / "demo_bunny5K_tss.json";

fs::path work_dir(const std::string& name) {
  const fs::path dir = fs::path(DD_OPT_CLI_TEST_WORK) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE_MESSAGE(in, path.string() << ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct SpawnOptions {
  bool resume = false;
  /// Run the tool without the right to write into folders whose mode forbids it: a process of
  /// root ignores permission bits, so its child gives up CAP_DAC_OVERRIDE first.
  bool honour_permissions = false;
};

/// Starts `dd_opt simulate` on the demo scene into `out`; stdout and stderr go to `log`.
pid_t spawn_simulate(const fs::path& out, const fs::path& log, SpawnOptions o = {}) {
  std::vector<std::string> args = {DD_OPT_CLI, "simulate", kScene.string(), "--frames", std::to_string(kFrames),
                                   "--out", out.string(), "--threads", "2", "--quiet", "--no-pictures"};
  if (o.resume) args.push_back("--resume");
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) _exit(126);
    dup2(fd, 1);
    dup2(fd, 2);
    if (o.honour_permissions && geteuid() == 0) {
      // Dropped from the bounding set, the capabilities are not regained by exec.
      if (prctl(PR_CAPBSET_DROP, CAP_DAC_OVERRIDE, 0, 0, 0) != 0 ||
          prctl(PR_CAPBSET_DROP, CAP_DAC_READ_SEARCH, 0, 0, 0) != 0) {
        std::fprintf(stderr, "test: cannot drop CAP_DAC_OVERRIDE: %s\n", std::strerror(errno));
        _exit(125);
      }
    }
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

/// Waits for `pid`; its exit status, or 128 + signal.
int wait_for(pid_t pid) {
  int status = 0;
  REQUIRE(waitpid(pid, &status, 0) == pid);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

int run_simulate(const fs::path& out, const fs::path& log, SpawnOptions o = {}) {
  return wait_for(spawn_simulate(out, log, o));
}

// --- comparing output folders ------------------------------------------------------------------

/// iterations.csv without its last column (time_s).
std::vector<std::string> csv_rows_without_times(const std::string& text) {
  std::vector<std::string> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) rows.push_back(line.substr(0, line.rfind(',')));
  return rows;
}

/// summary.json without the wall-clock figures.
nlohmann::json summary_without_times(nlohmann::json j) {
  for (const char* key : {"total_time_s", "mean_time_per_frame_s"}) j.erase(key);
  for (auto& f : j.at("frames")) {
    f.erase("time_s");
    f.erase("time_split_s");
  }
  return j;
}

/// scene.json without the output folder (each run has its own).
nlohmann::json scene_without_folder(const std::string& text) {
  nlohmann::json j = nlohmann::json::parse(text);
  j.at("output").erase("dir");
  return j;
}

/// Relative paths of the regular files under `dir`, sorted.
std::vector<std::string> files_under(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() || e.is_symlink()) names.push_back(fs::relative(e.path(), dir).string());
  std::sort(names.begin(), names.end());
  return names;
}

bool is_tmp(const std::string& name) { return name.size() > 4 && name.ends_with(".tmp"); }

std::string log_of(const fs::path& log) { return fs::exists(log) ? read_bytes(log) : std::string("(no log)"); }

/// `dir` after a finished run holds exactly the files of the uninterrupted run `ref`, equal byte
/// for byte, iterations.csv and summary.json up to their timings.
void check_same_outputs(const fs::path& ref, const fs::path& dir) {
  const std::vector<std::string> names = files_under(dir);
  CHECK(names == files_under(ref));
  for (const std::string& name : names) {
    INFO((dir / name).string());
    if (is_tmp(name)) {
      FAIL_CHECK("a temporary file is left");
      continue;
    }
    if (!fs::exists(ref / name)) continue;
    const std::string got = read_bytes(dir / name), want = read_bytes(ref / name);
    if (name == "iterations.csv")
      CHECK(csv_rows_without_times(got) == csv_rows_without_times(want));
    else if (name == "summary.json")
      CHECK(summary_without_times(nlohmann::json::parse(got)) == summary_without_times(nlohmann::json::parse(want)));
    else if (name == "scene.json")
      CHECK(scene_without_folder(got) == scene_without_folder(want));
    else
      CHECK_MESSAGE(got == want, "differs from the uninterrupted run's");
  }
}

/// The frame a checkpoint holds (its header: 8 magic bytes, then frame, nodes, dimension).
std::int64_t checkpoint_frame(const std::string& bytes) {
  std::int64_t frame = -1;
  REQUIRE(bytes.size() >= 16);
  std::memcpy(&frame, bytes.data() + 8, sizeof frame);
  return frame;
}

/// After a kill: no file of `dir` is half-written. Frame files and scene.json equal the
/// uninterrupted run's (the solve is deterministic), the checkpoint has the full size and a
/// frame it has reached, iterations.csv and summary.json are complete prefixes of the final
/// ones, frames.pvd is whole and lists only files of the final series. Returns the number of
/// temporary files the kill left.
int check_nothing_half_written(const fs::path& ref, const fs::path& dir) {
  int tmp = 0;
  for (const std::string& name : files_under(dir)) {
    INFO((dir / name).string() << " after the kill");
    if (is_tmp(name)) {
      ++tmp;
      continue;
    }
    const std::string got = read_bytes(dir / name), want = read_bytes(ref / name);
    if (name == "checkpoint.bin") {
      CHECK(got.size() == want.size());
      const std::int64_t frame = checkpoint_frame(got);
      CHECK(frame >= 1);
      CHECK(frame <= kFrames);
      if (frame == kFrames) CHECK(got == want);
    } else if (name == "iterations.csv") {
      CHECK(got.ends_with('\n'));
      const auto rows = csv_rows_without_times(got), all = csv_rows_without_times(want);
      REQUIRE(rows.size() <= all.size());
      CHECK(std::equal(rows.begin(), rows.end(), all.begin()));
    } else if (name == "summary.json") {
      nlohmann::json j;
      REQUIRE_NOTHROW(j = nlohmann::json::parse(got));
      const nlohmann::json part = summary_without_times(j), whole = summary_without_times(nlohmann::json::parse(want));
      REQUIRE(part.at("frames").size() <= whole.at("frames").size());
      for (std::size_t f = 0; f < part.at("frames").size(); ++f) CHECK(part["frames"][f] == whole["frames"][f]);
    } else if (name == "frames.pvd") {
      CHECK(got.ends_with("</VTKFile>\n"));
      std::istringstream lines(got);
      std::string line;
      while (std::getline(lines, line)) CHECK_MESSAGE(want.find(line) != std::string::npos, line);
    } else if (name == "scene.json") {
      nlohmann::json j;
      REQUIRE_NOTHROW(j = scene_without_folder(got));
      CHECK(j == scene_without_folder(want));
    } else {
      CHECK_MESSAGE(got == want, "differs from the uninterrupted run's file");
    }
  }
  return tmp;
}

/// The uninterrupted run every faulty one is compared with, and its wall time.
struct Reference {
  fs::path dir;
  double seconds = 0.0;
};

Reference reference_run(const fs::path& work) {
  Reference r{work / "reference"};
  const auto t0 = Clock::now();
  const int status = run_simulate(r.dir, work / "reference.log");
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  INFO(log_of(work / "reference.log"));
  REQUIRE(status == 0);
  REQUIRE(checkpoint_frame(read_bytes(r.dir / "checkpoint.bin")) == kFrames);
  return r;
}

// --- waiting for the tool to touch a file ------------------------------------------------------

/// Watches OUT and OUT/frames (created beforehand) for the creation or renaming of files.
class FileEvents {
 public:
  explicit FileEvents(const fs::path& out) {
    fs::create_directories(out / "frames");
    fd_ = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
    REQUIRE(fd_ >= 0);
    const uint32_t mask = IN_CREATE | IN_MOVED_TO;
    top_ = inotify_add_watch(fd_, out.c_str(), mask);
    frames_ = inotify_add_watch(fd_, (out / "frames").c_str(), mask);
    REQUIRE(top_ >= 0);
    REQUIRE(frames_ >= 0);
  }
  ~FileEvents() { close(fd_); }
  FileEvents(const FileEvents&) = delete;
  FileEvents& operator=(const FileEvents&) = delete;

  /// Blocks until the `occurrence`-th event `mask` on `name` (relative to OUT, e.g.
  /// "frames/0002.vtu.tmp") or until `pid` exits; true if the event came.
  bool wait(const std::string& name, uint32_t mask, int occurrence, pid_t pid) {
    int seen = 0;
    alignas(inotify_event) char buf[16384];
    for (;;) {
      pollfd p{fd_, POLLIN, 0};
      poll(&p, 1, 20);
      for (;;) {
        const ssize_t n = read(fd_, buf, sizeof buf);
        if (n <= 0) break;
        for (char* at = buf; at < buf + n;) {
          const auto* e = reinterpret_cast<const inotify_event*>(at);
          at += sizeof(inotify_event) + e->len;
          if (!(e->mask & mask) || e->len == 0) continue;
          const std::string file = (e->wd == frames_ ? "frames/" : "") + std::string(e->name);
          if (file == name && ++seen == occurrence) return true;
        }
      }
      int status = 0;
      if (waitpid(pid, &status, WNOHANG) == pid) {
        exited_status_ = status;
        return false;
      }
    }
  }
  /// When `wait` returned false: the wait status of the process, already reaped.
  std::optional<int> exited_status_;

 private:
  int fd_ = -1, top_ = -1, frames_ = -1;
};

/// Kills `pid` with SIGKILL and reaps it; true if it was still running.
bool kill_now(pid_t pid) {
  const bool alive = kill(pid, SIGKILL) == 0;
  int status = 0;
  waitpid(pid, &status, 0);
  return alive && WIFSIGNALED(status);
}

/// Resumes in `dir` until the run finishes, then compares it with the reference.
void resume_and_compare(const Reference& ref, const fs::path& dir, const fs::path& log) {
  const int status = run_simulate(dir, log, {.resume = true});
  INFO(log_of(log));
  REQUIRE(status == 0);
  check_same_outputs(ref.dir, dir);
}

}  // namespace

TEST_CASE("simulate killed at random moments resumes to the uninterrupted run's outputs") {
  const fs::path work = work_dir("faults_random_kills");
  const Reference ref = reference_run(work);
  std::mt19937 random(20261218);
  std::uniform_real_distribution<double> moment(0.02, 0.98);
  int killed = 0;
  constexpr int kTrials = 6;
  for (int trial = 0; trial < kTrials; ++trial) {
    const fs::path dir = work / ("trial" + std::to_string(trial));
    // Two kills in a row: the second one hits a resumed run.
    for (int k = 0; k < 2; ++k) {
      const double t = moment(random) * ref.seconds;
      CAPTURE(trial);
      CAPTURE(t);
      const pid_t pid = spawn_simulate(dir, work / "killed.log", {.resume = k > 0});
      std::this_thread::sleep_for(std::chrono::duration<double>(t));
      if (kill_now(pid)) ++killed;
      if (fs::exists(dir)) check_nothing_half_written(ref.dir, dir);
    }
    resume_and_compare(ref, dir, work / "resume.log");
  }
  MESSAGE(killed << " of " << 2 * kTrials << " kills hit a running process (reference run " << ref.seconds << " s)");
  CHECK(killed >= kTrials / 2);
}

TEST_CASE("simulate killed inside the atomic writes of its files resumes to the uninterrupted run's outputs") {
  const fs::path work = work_dir("faults_kills_in_writes");
  const Reference ref = reference_run(work);
  struct Moment {
    std::string file;  // relative to OUT
    int occurrence;
  };
  // The creation of each kind of temporary file, in early, middle and last frames.
  const std::vector<Moment> moments = {
      {"scene.json.tmp", 1},       {"frames/0000.vtu.tmp", 1},  {"frames/0002.obj.tmp", 1},
      {"frames/0003.vtu.tmp", 1},  {"frames.pvd.tmp", 3},       {"iterations.csv.tmp", 2},
      {"summary.json.tmp", 4},     {"checkpoint.bin.tmp", 1},   {"checkpoint.bin.tmp", 3},
      {"checkpoint.bin.tmp", kFrames}, {"frames/0006.vtu.tmp", 1}, {"summary.json.tmp", kFrames}};
  int left_tmp = 0;
  for (std::size_t m = 0; m < moments.size(); ++m) {
    const fs::path dir = work / ("moment" + std::to_string(m));
    CAPTURE(moments[m].file);
    CAPTURE(moments[m].occurrence);
    FileEvents events(dir);
    const pid_t pid = spawn_simulate(dir, work / "killed.log");
    const bool seen = events.wait(moments[m].file, IN_CREATE, moments[m].occurrence, pid);
    INFO(log_of(work / "killed.log"));
    REQUIRE_MESSAGE(seen, "the run ended before writing the file");
    CHECK(kill_now(pid));
    left_tmp += check_nothing_half_written(ref.dir, dir) > 0;
    resume_and_compare(ref, dir, work / "resume.log");
  }
  // The kills are meant to land inside the writes; most leave the temporary file behind.
  MESSAGE(left_tmp << " of " << moments.size() << " kills left a temporary file");
  CHECK(left_tmp >= 1);
}

TEST_CASE("simulate stops with the file and the reason when a write fails, keeps its checkpoint, and resumes") {
  const fs::path work = work_dir("faults_failed_writes");
  const Reference ref = reference_run(work);
  struct Fault {
    std::string file;  // the file whose write fails, relative to OUT
    std::string how;   // "disk full" or "read-only folder"
  };
  // Each fault starts once the checkpoint of frame 3 is in place, while frame 4 is being solved.
  const std::vector<Fault> faults = {{"frames/0004.vtu", "disk full"},
                                     {"iterations.csv", "disk full"},
                                     {"summary.json", "disk full"},
                                     {"checkpoint.bin", "disk full"},
                                     {"frames/0004.obj", "read-only folder"},
                                     // OUT's first file of a frame: the frame files are in OUT/frames
                                     {"frames.pvd", "read-only folder"}};
  for (std::size_t k = 0; k < faults.size(); ++k) {
    const Fault& fault = faults[k];
    CAPTURE(fault.file);
    CAPTURE(fault.how);
    const fs::path dir = work / ("fault" + std::to_string(k));
    const fs::path log = work / "failed.log";
    const bool read_only = fault.how == "read-only folder";
    FileEvents events(dir);
    const pid_t pid = spawn_simulate(dir, log, {.honour_permissions = read_only});
    REQUIRE(events.wait("checkpoint.bin", IN_MOVED_TO, 3, pid));
    // Frame 4 takes tenths of a second to solve: the fault is in place before its writes.
    const std::string checkpoint = read_bytes(dir / "checkpoint.bin");
    REQUIRE(checkpoint_frame(checkpoint) == 3);
    const fs::path folder = (dir / fault.file).parent_path();
    if (read_only)
      fs::permissions(folder, fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write,
                      fs::perm_options::remove);
    else  // the temporary file that the write opens is /dev/full: every write to it fails with ENOSPC
      fs::create_symlink("/dev/full", dir / (fault.file + ".tmp"));
    const int status = wait_for(pid);
    const std::string message = log_of(log);
    INFO(message);
    CHECK(status == 1);
    const std::string reason = read_only ? "Permission denied" : "No space left on device";
    CHECK(message.find((dir / fault.file).string() + ": cannot ") != std::string::npos);
    CHECK(message.find(reason) != std::string::npos);
    CHECK(read_bytes(dir / "checkpoint.bin") == checkpoint);
    // Repaired, the run resumes from frame 3 to the uninterrupted run's outputs.
    if (read_only)
      fs::permissions(folder, fs::perms::owner_write, fs::perm_options::add);
    else
      CHECK_FALSE(fs::exists(fs::symlink_status(dir / (fault.file + ".tmp"))));  // removed by the failed write
    resume_and_compare(ref, dir, work / "resume.log");
  }
}
