#pragma once
// A program running beside the test, its stdout and stderr collected line by line on a thread
// of their own, for tests that talk to a server the program starts (`tofnav serve`):
//
//   test::ChildProcess serve({exe, "serve", rec, "--igtl-port", "0"});
//   auto first = serve.wait_line(std::chrono::seconds(60));   // its first stdout line
//   ... connect clients ...
//   const int code = serve.wait_exit(std::chrono::minutes(5)); // -1 on timeout (then killed)

#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace tofnav::test {

class ChildProcess {
 public:
  explicit ChildProcess(const std::vector<std::string>& argv) {
    int out[2], err[2];
    if (pipe(out) != 0 || pipe(err) != 0) throw std::runtime_error("pipe failed");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, out[1], 1);
    posix_spawn_file_actions_adddup2(&actions, err[1], 2);
    for (int fd : {out[0], out[1], err[0], err[1]}) posix_spawn_file_actions_addclose(&actions, fd);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    const int rc = posix_spawn(&pid_, args[0], &actions, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    close(out[1]);
    close(err[1]);
    if (rc != 0) {
      close(out[0]);
      close(err[0]);
      throw std::runtime_error("cannot start " + argv.front());
    }
    reader_ = std::thread([this, o = out[0], e = err[0]] { read(o, e); });
  }
  ~ChildProcess() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      reap(true);
    }
    if (reader_.joinable()) reader_.join();
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  /// The next stdout line not yet taken, waiting up to `timeout`.
  std::optional<std::string> wait_line(std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    changed_.wait_for(lock, timeout, [&] { return taken_ < lines_.size() || closed_; });
    if (taken_ < lines_.size()) return lines_[taken_++];
    return std::nullopt;
  }
  void signal(int sig) {
    if (pid_ > 0) kill(pid_, sig);
  }
  /// The exit code; -1 (and the child killed) when it has not exited within `timeout`.
  int wait_exit(std::chrono::milliseconds timeout) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (pid_ > 0 && std::chrono::steady_clock::now() < until) {
      if (reap(false)) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      reap(true);
      exit_code_ = -1;
    }
    if (reader_.joinable()) reader_.join();
    return exit_code_;
  }
  std::vector<std::string> lines() {
    std::lock_guard lock(mutex_);
    return lines_;
  }
  std::string err() {
    std::lock_guard lock(mutex_);
    return err_;
  }

 private:
  bool reap(bool block) {
    int status = 0;
    const pid_t r = waitpid(pid_, &status, block ? 0 : WNOHANG);
    if (r != pid_) return false;
    exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    pid_ = -1;
    return true;
  }
  void read(int out, int err) {
    std::string partial;
    bool out_open = true, err_open = true;
    char buf[65536];
    while (out_open || err_open) {
      pollfd fds[2] = {{out_open ? out : -1, POLLIN, 0}, {err_open ? err : -1, POLLIN, 0}};
      if (poll(fds, 2, 200) <= 0) continue;
      for (int i = 0; i < 2; ++i) {
        if (!(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
        const ssize_t n = ::read(i == 0 ? out : err, buf, sizeof buf);
        std::lock_guard lock(mutex_);
        if (n <= 0) {
          (i == 0 ? out_open : err_open) = false;
          continue;
        }
        if (i == 1) {
          err_.append(buf, static_cast<std::size_t>(n));
          continue;
        }
        partial.append(buf, static_cast<std::size_t>(n));
        for (std::size_t nl; (nl = partial.find('\n')) != std::string::npos;) {
          lines_.push_back(partial.substr(0, nl));
          partial.erase(0, nl + 1);
        }
        changed_.notify_all();
      }
    }
    close(out);
    close(err);
    std::lock_guard lock(mutex_);
    closed_ = true;
    changed_.notify_all();
  }

  pid_t pid_ = -1;
  int exit_code_ = -1;
  std::thread reader_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<std::string> lines_;
  std::size_t taken_ = 0;
  std::string err_;
  bool closed_ = false;
};

}  // namespace tofnav::test
