#pragma once
// The OpenIGTLink server of `tofnav serve`: every processed frame's TRANSFORM and STRING messages
// to every connected client (3D Slicer's OpenIGTLinkIF, PLUS clients), GET_STATUS answered.
// Messages are packed by libopenigtlink; the sockets are our own: one listening socket bound to
// the `listen` address only, nonblocking client sockets served by one I/O thread with poll().
// A slow client never stalls publish() or the other clients: its queue is bounded (oldest messages
// dropped) and it is disconnected after max_backlog_s behind. A client sending garbage (bad
// header, wrong CRC, huge body size) is disconnected alone.

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/result.hpp"
#include "net/igtl_frame.hpp"
#include "net/igtl_socket.hpp"

namespace tofnav::net {

struct IgtlServerOptions {
  std::string listen = "127.0.0.1";  ///< address to bind (IPv4 dotted or "localhost")
  int port = 18944;                  ///< 0 = a free port (see IgtlServer::port())
  int max_clients = 64;              ///< connections beyond are refused (closed at once)
  std::size_t max_queue_bytes = 4u
                                << 20;  ///< per client; beyond it the oldest messages are dropped
  double max_backlog_s = 2.0;  ///< a client whose oldest unsent message is older is disconnected
  /// OpenIGTLink header version of the messages sent: 1 = protocol version 2 (and 1), what
  /// libopenigtlink 1.11 writes and every receiver reads, Slicer's OpenIGTLinkIF included;
  /// 2 = protocol 3's extended header (a 1.11 client misreads it). STATUS answers use the
  /// request's header version.
  int header_version = 1;
  std::string device_name = "tofnav";        ///< device name of the STATUS answer
  std::size_t max_incoming_body = 1u << 20;  ///< a client announcing a larger body is disconnected
  /// SO_SNDBUF of client sockets (0 = the kernel's, autotuned up to MBs): the kernel buffers this
  /// much (doubled) beyond the queue before a stalled client shows as behind.
  int send_buffer_bytes = 32 * 1024;
};

struct IgtlServerStats {
  int clients = 0;
  long frames_published = 0;
  long messages_sent = 0;
  long messages_dropped = 0;  ///< dropped from full client queues (oldest first)
  long clients_accepted = 0;
  long clients_dropped_slow = 0;  ///< disconnected after max_backlog_s behind
  long clients_dropped_bad = 0;   ///< disconnected for sending bytes that are not OpenIGTLink
  long status_answered = 0;
  long clients_refused = 0;           ///< connections closed at once: max_clients reached
  std::string last_bad_client_error;  ///< why the last bad client was disconnected
};

class IgtlServer {
 public:
  static Result<std::unique_ptr<IgtlServer>> start(const IgtlServerOptions& options);
  ~IgtlServer();  ///< stops its threads, closes every socket
  IgtlServer(const IgtlServer&) = delete;
  IgtlServer& operator=(const IgtlServer&) = delete;

  int port() const { return endpoint_.port; }  ///< the bound port (the real one when port was 0)
  std::string address() const;                 ///< "127.0.0.1:PORT"
  int client_count() const;
  /// Blocks until at least n clients are connected or `stop` becomes true (polls it); true when n
  /// reached.
  bool wait_for_clients(int n, const std::atomic<bool>& stop);
  /// Packs the frame's messages once and queues them to every connected client; never blocks on a
  /// client. Throws std::invalid_argument for a STRING over 65535 bytes (the format's limit).
  void publish(const IgtlFrame& frame);
  /// What GET_STATUS is answered with (STATUS message, code per igtl::StatusMessage, e.g.
  /// STATUS_OK = 1).
  void set_status(int code, std::string message);
  IgtlServerStats stats() const;

 private:
  struct Client;
  IgtlServer(const IgtlServerOptions& options, IgtlFd listen_fd, IgtlFd wake_fd,
             IgtlEndpoint endpoint);
  void run();
  void serve_clients(const std::vector<short>& revents);  ///< revents of clients_[i]
  void accept_clients();
  bool read_client(Client& client);
  bool write_client(Client& client);
  void answer_status(Client& client, int header_version);
  void wake() const;

  IgtlServerOptions options_;
  IgtlFd listen_fd_;
  IgtlFd wake_fd_;  ///< eventfd: publish() and the destructor wake the I/O thread
  IgtlEndpoint endpoint_;
  mutable std::mutex mutex_;  ///< guards everything below but stop_ and thread_
  std::condition_variable clients_changed_;
  std::vector<std::unique_ptr<Client>> clients_;
  IgtlServerStats stats_;
  int status_code_ = 1;  // igtl::StatusMessage::STATUS_OK
  std::string status_message_ = "ok";
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace tofnav::net
