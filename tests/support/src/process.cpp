#include "lola/test/process.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <fstream>
#include <iterator>
#include <mutex>
#include <sstream>
#include <stdexcept>

extern char** environ;

namespace lola::test {
namespace {

using Clock = std::chrono::steady_clock;

ExitStatus decode(int raw) {
  ExitStatus status;
  if (WIFSIGNALED(raw)) {
    status.signal = WTERMSIG(raw);
  } else {
    status.code = WEXITSTATUS(raw);
  }
  return status;
}

// The content of a /proc file; what could be read if the process vanishes meanwhile (an
// ifstream throws from underflow() on that ESRCH).
std::string read_whole(const std::string& path) {
  std::string content;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return content;
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n > 0) {
      content.append(buffer, static_cast<std::size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  ::close(fd);
  return content;
}

// The environment of the child: the test's, with `overrides` set.
std::vector<std::string> child_environment(const std::map<std::string, std::string>& overrides) {
  std::vector<std::string> entries;
  for (char** entry = environ; *entry != nullptr; ++entry) {
    const std::string text(*entry);
    if (overrides.count(text.substr(0, text.find('='))) == 0) entries.push_back(text);
  }
  for (const auto& [name, value] : overrides)
    entries.push_back(name + "=" + value);
  return entries;
}

std::vector<char*> pointers(std::vector<std::string>& strings) {
  std::vector<char*> result;
  for (auto& text : strings)
    result.push_back(text.data());
  result.push_back(nullptr);
  return result;
}

}  // namespace

std::string ExitStatus::describe() const {
  if (exited()) return "exit code " + std::to_string(code);
  const char* name = sigabbrev_np(signal);
  return std::string("killed by SIG") + (name != nullptr ? name : std::to_string(signal).c_str());
}

struct Process::Output {
  mutable std::mutex mutex;
  mutable std::condition_variable changed;
  std::vector<std::string> lines[2];
  std::string partial[2];
  bool closed[2] = {false, false};
};

Process::Process(const Options& options) : output_(std::make_unique<Output>()) {
  if (options.argv.empty()) throw std::runtime_error("Process: empty argv");
  int out_pipe[2];
  int err_pipe[2];
  if (pipe2(out_pipe, O_CLOEXEC) != 0) throw std::runtime_error("pipe2 failed");
  if (pipe2(err_pipe, O_CLOEXEC) != 0) {
    close(out_pipe[0]);
    close(out_pipe[1]);
    throw std::runtime_error("pipe2 failed");
  }

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, err_pipe[1], STDERR_FILENO);

  // Own process group (so the destructor can kill everything it started), no blocked
  // signals, and default actions for the signals a test runner may ignore or block.
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  posix_spawnattr_setflags(&attributes,
                           POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  posix_spawnattr_setpgroup(&attributes, 0);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attributes, &none);
  sigset_t defaults;
  sigemptyset(&defaults);
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE, SIGCHLD})
    sigaddset(&defaults, sig);
  posix_spawnattr_setsigdefault(&attributes, &defaults);

  std::vector<std::string> argv = options.argv;
  std::vector<std::string> env = child_environment(options.env);
  auto argv_pointers = pointers(argv);
  auto env_pointers = pointers(env);
  const int error = posix_spawnp(&pid_, argv[0].c_str(), &actions, &attributes,
                                 argv_pointers.data(), env_pointers.data());
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  close(out_pipe[1]);
  close(err_pipe[1]);
  if (error != 0) {
    close(out_pipe[0]);
    close(err_pipe[0]);
    throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(error));
  }
  out_fd_ = out_pipe[0];
  err_fd_ = err_pipe[0];
  reader_ = std::thread([this] { read_output(); });
}

Process::~Process() {
  if (!status_) {
    kill(-pid_, SIGKILL);
    int raw = 0;
    while (waitpid(pid_, &raw, 0) < 0 && errno == EINTR) {
    }
  }
  stop_reading_ = true;
  reader_.join();
  close(out_fd_);
  close(err_fd_);
}

void Process::read_output() {
  pollfd fds[2] = {{out_fd_, POLLIN, 0}, {err_fd_, POLLIN, 0}};
  char buffer[65536];
  // Polls with a timeout, so the destructor can stop this thread even if a grandchild keeps
  // the pipes open.
  while (!stop_reading_ && (fds[0].fd >= 0 || fds[1].fd >= 0)) {
    if (poll(fds, 2, 100) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
      const ssize_t count = read(fds[i].fd, buffer, sizeof buffer);
      if (count < 0 && errno == EINTR) continue;
      std::lock_guard<std::mutex> lock(output_->mutex);
      std::string& partial = output_->partial[i];
      if (count > 0) {
        partial.append(buffer, static_cast<std::size_t>(count));
        std::size_t newline;
        while ((newline = partial.find('\n')) != std::string::npos) {
          output_->lines[i].push_back(partial.substr(0, newline));
          partial.erase(0, newline + 1);
        }
      } else {
        if (!partial.empty()) output_->lines[i].push_back(partial);
        partial.clear();
        output_->closed[i] = true;
        fds[i].fd = -1;
      }
      output_->changed.notify_all();
    }
  }
}

bool Process::send_signal(int signal) {
  if (status_) return false;
  return kill(pid_, signal) == 0;
}

std::optional<ExitStatus> Process::wait(Milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (!status_) {
    int raw = 0;
    const pid_t result = waitpid(pid_, &raw, WNOHANG);
    if (result == pid_) {
      status_ = decode(raw);
    } else if (result < 0 && errno != EINTR) {
      throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
    } else if (Clock::now() >= deadline) {
      return std::nullopt;
    } else {
      std::this_thread::sleep_for(Milliseconds(5));
    }
  }
  // The last lines may still be in the pipes; a second is plenty even on a busy machine.
  std::unique_lock<std::mutex> lock(output_->mutex);
  output_->changed.wait_for(lock, std::chrono::seconds(1),
                            [this] { return output_->closed[0] && output_->closed[1]; });
  return status_;
}

std::optional<LineMatch> Process::wait_for_line(
    Stream stream, const std::function<bool(const std::string&)>& match, Milliseconds timeout,
    std::size_t from) const {
  const int i = stream == Stream::out ? 0 : 1;
  const auto deadline = Clock::now() + timeout;
  std::unique_lock<std::mutex> lock(output_->mutex);
  std::size_t next = from;
  for (;;) {
    const auto& lines = output_->lines[i];
    for (; next < lines.size(); ++next) {
      if (match(lines[next])) return LineMatch{next, lines[next]};
    }
    if (output_->closed[i]) return std::nullopt;
    if (output_->changed.wait_until(lock, deadline) == std::cv_status::timeout &&
        output_->lines[i].size() == next) {
      return std::nullopt;
    }
  }
}

std::vector<std::string> Process::lines(Stream stream) const {
  std::lock_guard<std::mutex> lock(output_->mutex);
  return output_->lines[stream == Stream::out ? 0 : 1];
}

std::string Process::transcript() const {
  std::lock_guard<std::mutex> lock(output_->mutex);
  std::ostringstream text;
  for (int i = 0; i < 2; ++i) {
    text << (i == 0 ? "--- stdout ---\n" : "--- stderr ---\n");
    for (const auto& line : output_->lines[i])
      text << line << '\n';
    if (!output_->partial[i].empty()) text << output_->partial[i] << '\n';
  }
  return text.str();
}

RunResult run(const Process::Options& options, Milliseconds timeout) {
  Process process(options);
  RunResult result;
  result.status = process.wait(timeout);
  if (!result.status) {
    kill(-process.pid(), SIGKILL);
    process.wait(Milliseconds(5000));
  }
  for (const auto& line : process.lines(Stream::out))
    result.out += line + '\n';
  for (const auto& line : process.lines(Stream::err))
    result.err += line + '\n';
  return result;
}

bool process_running(pid_t pid) {
  // "pid (comm) S ...": the state letter follows the last ')'.
  const std::string stat = read_whole("/proc/" + std::to_string(pid) + "/stat");
  const auto paren = stat.rfind(')');
  return paren != std::string::npos && paren + 2 < stat.size() && stat[paren + 2] != 'Z';
}

std::vector<pid_t> processes_mentioning(const std::string& text) {
  std::vector<pid_t> found;
  DIR* proc = opendir("/proc");
  if (proc == nullptr) return found;
  while (const dirent* entry = readdir(proc)) {
    char* end = nullptr;
    const long pid = std::strtol(entry->d_name, &end, 10);
    if (pid <= 0 || *end != '\0' || pid == getpid()) continue;
    const std::string base = std::string("/proc/") + entry->d_name;
    const bool mentions = read_whole(base + "/environ").find(text) != std::string::npos ||
                          read_whole(base + "/cmdline").find(text) != std::string::npos;
    if (mentions && process_running(static_cast<pid_t>(pid))) {
      found.push_back(static_cast<pid_t>(pid));
    }
  }
  closedir(proc);
  return found;
}

}  // namespace lola::test
