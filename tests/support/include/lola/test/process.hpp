// Child processes for integration tests: start one with its output captured line by line,
// wait for a line or for its end with a deadline, signal it. Nothing here waits forever, and a
// Process that goes out of scope kills what it started: a failing test leaves no process behind.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace lola::test {

using Milliseconds = std::chrono::milliseconds;

// How a process ended.
struct ExitStatus {
  int code = 0;    // the exit code, when it exited
  int signal = 0;  // the signal number, when a signal killed it
  bool exited() const { return signal == 0; }
  bool success() const { return signal == 0 && code == 0; }
  std::string describe() const;  // "exit code 3", "killed by SIGKILL"
};

enum class Stream { out, err };

struct LineMatch {
  std::size_t index;  // position among the lines of its stream, for a later wait_for_line
  std::string text;
};

// A child process in its own process group, with stdin from /dev/null and stdout and stderr
// read by a thread into lines. The destructor SIGKILLs the group if the process has not been
// waited for, and reaps it.
class Process {
 public:
  struct Options {
    std::vector<std::string> argv;           // argv[0] is looked up on PATH if it has no '/'
    std::map<std::string, std::string> env;  // set in the child, over the test's environment
  };

  explicit Process(const Options& options);  // throws std::runtime_error if it cannot start
  ~Process();
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }

  // Sends a signal to the process (not its group); false if it has already been reaped.
  bool send_signal(int signal);

  // Waits for the end of the process, then (briefly) for the rest of its output.
  // nullopt if it still runs at the deadline.
  std::optional<ExitStatus> wait(Milliseconds timeout);

  // Waits for a line of `stream`, at index `from` or later, that `match` accepts.
  std::optional<LineMatch> wait_for_line(Stream stream,
                                         const std::function<bool(const std::string&)>& match,
                                         Milliseconds timeout, std::size_t from = 0) const;

  std::vector<std::string> lines(Stream stream) const;

  // Everything the process printed, stdout then stderr, for failure messages.
  std::string transcript() const;

 private:
  struct Output;

  void read_output();

  pid_t pid_ = -1;
  int out_fd_ = -1;
  int err_fd_ = -1;
  std::optional<ExitStatus> status_;
  std::unique_ptr<Output> output_;
  std::atomic<bool> stop_reading_{false};
  std::thread reader_;
};

// Runs a command to its end and returns how it ended (nullopt: it was killed at the deadline)
// and its output.
struct RunResult {
  std::optional<ExitStatus> status;
  std::string out;
  std::string err;
};
RunResult run(const Process::Options& options, Milliseconds timeout);

// True while the process exists and is not a zombie.
bool process_running(pid_t pid);

// The live processes (zombies left out) whose environment or command line contains `text`.
std::vector<pid_t> processes_mentioning(const std::string& text);

}  // namespace lola::test
