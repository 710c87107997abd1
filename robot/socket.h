// Plain TCP for the robot protocol: a listening socket bound to 127.0.0.1
// only (port 0: the OS picks one), and a connection that sends and receives
// newline-delimited lines. No HTTP and no JSON here (robot/protocol.h parses
// the lines with nlohmann-json; the cameras use cpp-httplib).
#pragma once

#include <mutex>
#include <string>

namespace autocal::robot {

// The longest line a peer may send (a state of 64 joints is well under 4 KiB).
constexpr size_t kMaxLine = 64 * 1024;

class Connection {
 public:
  Connection() = default;
  explicit Connection(int fd) : fd_(fd) {}
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  // Connects to host:port (numeric IPv4 or "localhost"); false with `error`.
  bool Connect(const std::string& host, int port, double timeout_s, std::string* error);
  bool ok() const { return fd_ >= 0; }
  // Sends one line (a newline is added); thread-safe; false when the peer is gone.
  bool SendLine(const std::string& line);
  enum class Read { kLine, kTimeout, kClosed, kTooLong };
  // The next line, waiting at most timeout_s.
  Read ReadLine(std::string* line, double timeout_s);
  // Ends the connection both ways, waking a reader blocked on it (safe while
  // another thread reads; Close afterwards).
  void Shutdown();
  void Close();

 private:
  int fd_ = -1;
  std::string buffer_;
  std::mutex send_mutex_;
};

class Listener {
 public:
  ~Listener();
  // Binds 127.0.0.1:port (0: any free port) and listens; false with `error`
  // ("port in use" named).
  bool Listen(int port, std::string* error);
  int port() const { return port_; }
  // The next client, waiting at most timeout_s; −1 on timeout or when closed.
  int Accept(double timeout_s);
  void Close();

 private:
  int fd_ = -1;
  int port_ = 0;
};

// "tcp://host:port" → host and port; false when malformed.
bool ParseTcpUrl(const std::string& url, std::string* host, int* port);

}  // namespace autocal::robot
