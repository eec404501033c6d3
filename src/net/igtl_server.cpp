#include "net/igtl_server.hpp"

#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "net/igtl_input_parser.hpp"
#include "net/igtl_messages.hpp"
#include "net/igtl_send_queue.hpp"

namespace tofnav::net {
namespace {

constexpr int kIgtlPollTimeoutMs = 50;   // backlog ages are checked at least this often
constexpr int kIgtlListenBacklog = 128;  // pending connections the kernel holds
constexpr std::size_t kIgtlReadChunk = 64 * 1024;
constexpr int kIgtlReadsPerPass = 4;  // bounds one client's reading in a pass (256 KB)

double igtl_now_epoch_s() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

Status check_igtl_options(const IgtlServerOptions& o) {
  if (o.header_version != 1 && o.header_version != 2) {
    return fail("OpenIGTLink server: header_version " + std::to_string(o.header_version) +
                " (expected 1 or 2)");
  }
  if (o.max_clients < 1) return fail("OpenIGTLink server: max_clients must be at least 1");
  if (o.max_queue_bytes == 0) return fail("OpenIGTLink server: max_queue_bytes must be positive");
  if (!(o.max_backlog_s > 0)) return fail("OpenIGTLink server: max_backlog_s must be positive");
  if (o.send_buffer_bytes < 0) return fail("OpenIGTLink server: send_buffer_bytes is negative");
  return ok_status();
}

}  // namespace

struct IgtlServer::Client {
  Client(IgtlFd socket, const IgtlServerOptions& o)
      : fd(std::move(socket)), out(o.max_queue_bytes), in(o.max_incoming_body) {}
  IgtlFd fd;
  IgtlSendQueue out;
  IgtlInputParser in;
};

Result<std::unique_ptr<IgtlServer>> IgtlServer::start(const IgtlServerOptions& options) {
  if (Status s = check_igtl_options(options); !s) return s.take_error();
  Result<IgtlFd> listen_fd = igtl_listen(options.listen, options.port, kIgtlListenBacklog);
  if (!listen_fd) return listen_fd.take_error();
  Result<IgtlEndpoint> endpoint = igtl_local_endpoint(listen_fd->get());
  if (!endpoint) return fail("OpenIGTLink server: " + endpoint.error());
  IgtlFd wake_fd(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC));
  if (wake_fd.get() < 0)
    return fail(std::string("OpenIGTLink server: eventfd(): ") + std::strerror(errno));
  return std::unique_ptr<IgtlServer>(
      new IgtlServer(options, std::move(*listen_fd), std::move(wake_fd), *endpoint));
}

IgtlServer::IgtlServer(const IgtlServerOptions& options, IgtlFd listen_fd, IgtlFd wake_fd,
                       IgtlEndpoint endpoint)
    : options_(options),
      listen_fd_(std::move(listen_fd)),
      wake_fd_(std::move(wake_fd)),
      endpoint_(std::move(endpoint)) {
  thread_ = std::thread([this] { run(); });
}

IgtlServer::~IgtlServer() {
  stop_ = true;
  wake();
  if (thread_.joinable()) thread_.join();
}

std::string IgtlServer::address() const {
  return endpoint_.address + ":" + std::to_string(endpoint_.port);
}

int IgtlServer::client_count() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(clients_.size());
}

bool IgtlServer::wait_for_clients(int n, const std::atomic<bool>& stop) {
  std::unique_lock lock(mutex_);
  while (static_cast<int>(clients_.size()) < n && !stop.load()) {
    clients_changed_.wait_for(lock, std::chrono::milliseconds(20));
  }
  return static_cast<int>(clients_.size()) >= n;
}

void IgtlServer::publish(const IgtlFrame& frame) {
  const std::vector<IgtlPacked> messages = pack_igtl_frame(frame, options_.header_version);
  const auto now = IgtlSendQueue::Clock::now();
  {
    std::lock_guard lock(mutex_);
    for (const auto& client : clients_) {
      for (const IgtlPacked& message : messages) {
        stats_.messages_dropped += client->out.push(message, now);
      }
    }
    ++stats_.frames_published;
  }
  wake();
}

void IgtlServer::set_status(int code, std::string message) {
  std::lock_guard lock(mutex_);
  status_code_ = code;
  status_message_ = std::move(message);
}

IgtlServerStats IgtlServer::stats() const {
  std::lock_guard lock(mutex_);
  IgtlServerStats s = stats_;
  s.clients = static_cast<int>(clients_.size());
  return s;
}

void IgtlServer::wake() const {
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = ::write(wake_fd_.get(), &one, sizeof one);
}

void IgtlServer::run() {
  std::vector<pollfd> fds;
  std::vector<short> revents;
  while (!stop_) {
    fds.assign({pollfd{wake_fd_.get(), POLLIN, 0}, pollfd{listen_fd_.get(), POLLIN, 0}});
    {
      std::lock_guard lock(mutex_);
      for (const auto& client : clients_) {
        const short events = client->out.empty() ? POLLIN : POLLIN | POLLOUT;
        fds.push_back(pollfd{client->fd.get(), events, 0});
      }
    }
    if (::poll(fds.data(), fds.size(), kIgtlPollTimeoutMs) < 0) {
      if (errno != EINTR)
        std::this_thread::sleep_for(std::chrono::milliseconds(kIgtlPollTimeoutMs));
      continue;  // ENOMEM and the like: tried again; revents are not valid
    }
    if (fds[0].revents & POLLIN) {
      std::uint64_t count = 0;
      [[maybe_unused]] const ssize_t n = ::read(wake_fd_.get(), &count, sizeof count);
    }
    revents.clear();
    for (std::size_t i = 2; i < fds.size(); ++i) revents.push_back(fds[i].revents);
    serve_clients(revents);
    if (fds[1].revents & POLLIN) accept_clients();
  }
}

void IgtlServer::serve_clients(const std::vector<short>& revents) {
  std::lock_guard lock(mutex_);
  const auto now = IgtlSendQueue::Clock::now();
  const auto max_backlog = std::chrono::duration<double>(options_.max_backlog_s);
  std::vector<std::unique_ptr<Client>> kept;
  kept.reserve(clients_.size());
  for (std::size_t i = 0; i < clients_.size(); ++i) {
    Client& client = *clients_[i];
    // clients_ changes only on this thread (here and in accept_clients, after this pass).
    const short events = i < revents.size() ? revents[i] : 0;
    bool keep = true;
    if (events & (POLLIN | POLLHUP | POLLERR)) keep = read_client(client);
    if (keep && !client.out.empty()) keep = write_client(client);
    if (keep) {
      const auto backlog = client.out.backlog(now);
      if (backlog && *backlog > max_backlog) {
        keep = false;
        ++stats_.clients_dropped_slow;
      }
    }
    if (keep) kept.push_back(std::move(clients_[i]));
  }
  const bool changed = kept.size() != clients_.size();
  clients_ = std::move(kept);
  if (changed) clients_changed_.notify_all();
}

void IgtlServer::accept_clients() {
  std::lock_guard lock(mutex_);
  while (true) {
    IgtlFd fd(::accept4(listen_fd_.get(), nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC));
    if (fd.get() < 0) return;  // EAGAIN: none left (or a transient error: retried next pass)
    if (static_cast<int>(clients_.size()) >= options_.max_clients) {
      ++stats_.clients_refused;
      continue;  // closed at once
    }
    const int on = 1;
    ::setsockopt(fd.get(), IPPROTO_TCP, TCP_NODELAY, &on, sizeof on);
    if (options_.send_buffer_bytes > 0) {
      ::setsockopt(fd.get(), SOL_SOCKET, SO_SNDBUF, &options_.send_buffer_bytes,
                   sizeof options_.send_buffer_bytes);
    }
    clients_.push_back(std::make_unique<Client>(std::move(fd), options_));
    ++stats_.clients_accepted;
    clients_changed_.notify_all();
  }
}

bool IgtlServer::read_client(Client& client) {
  std::uint8_t buffer[kIgtlReadChunk];
  for (int pass = 0; pass < kIgtlReadsPerPass; ++pass) {
    const ssize_t n = ::recv(client.fd.get(), buffer, sizeof buffer, 0);
    if (n == 0) return false;  // the peer closed
    if (n < 0) return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR;
    auto messages = client.in.feed(buffer, static_cast<std::size_t>(n));
    if (!messages) {
      ++stats_.clients_dropped_bad;
      stats_.last_bad_client_error = messages.error();
      return false;
    }
    for (const IgtlIncomingMessage& message : *messages) {
      if (message.type == "GET_STATUS") answer_status(client, message.header_version);
    }
  }
  return true;
}

bool IgtlServer::write_client(Client& client) {
  while (!client.out.empty()) {
    const ssize_t n =
        ::send(client.fd.get(), client.out.front_data(), client.out.front_size(), MSG_NOSIGNAL);
    if (n < 0) return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR;
    if (client.out.consume(static_cast<std::size_t>(n))) ++stats_.messages_sent;
  }
  return true;
}

void IgtlServer::answer_status(Client& client, int header_version) {
  auto message = std::make_shared<const IgtlBytes>(pack_igtl_status(
      options_.device_name, status_code_, status_message_, igtl_now_epoch_s(), header_version));
  stats_.messages_dropped += client.out.push(std::move(message), IgtlSendQueue::Clock::now());
  ++stats_.status_answered;
}

}  // namespace tofnav::net
