#include "robot/socket.h"

#include <arpa/inet.h>
#include <cerrno>
#include <cstring>
#include <sstream>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <regex>

namespace autocal::robot {

namespace {

int Millis(double seconds) { return seconds <= 0 ? 0 : static_cast<int>(seconds * 1000 + 0.5); }

}  // namespace

Connection::~Connection() { Close(); }

void Connection::Shutdown() {
  if (fd_ >= 0) ::shutdown(fd_, SHUT_RDWR);
}

void Connection::Close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool Connection::Connect(const std::string& host, int port, double timeout_s, std::string* error) {
  Close();
  addrinfo hints{}, *found = nullptr;
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_STREAM;
  if (getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found) != 0 || !found) {
    *error = "cannot resolve the host '" + host + "'";
    return false;
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  // Retried until the deadline: a robot (or sim-robot) may still be starting.
  while (true) {
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd_ >= 0 && ::connect(fd_, found->ai_addr, found->ai_addrlen) == 0) break;
    const int e = errno;
    Close();
    if (std::chrono::steady_clock::now() >= deadline) {
      freeaddrinfo(found);
      std::ostringstream m;
      m << "cannot connect to " << host << ":" << port << " (" << std::strerror(e) << ") within " << timeout_s
        << " s; start the robot (or autocal sim-robot) there, or give its address with --robot";
      *error = m.str();
      return false;
    }
    ::usleep(50000);
  }
  freeaddrinfo(found);
  const int one = 1;
  setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  return true;
}

bool Connection::SendLine(const std::string& line) {
  std::lock_guard<std::mutex> lock(send_mutex_);
  if (fd_ < 0) return false;
  const std::string data = line + "\n";
  size_t sent = 0;
  while (sent < data.size()) {
    const ssize_t n = ::send(fd_, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    sent += static_cast<size_t>(n);
  }
  return true;
}

Connection::Read Connection::ReadLine(std::string* line, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (true) {
    const size_t at = buffer_.find('\n');
    if (at != std::string::npos) {
      *line = buffer_.substr(0, at);
      if (!line->empty() && line->back() == '\r') line->pop_back();
      buffer_.erase(0, at + 1);
      return Read::kLine;
    }
    if (buffer_.size() > kMaxLine) {
      buffer_.clear();
      return Read::kTooLong;
    }
    if (fd_ < 0) return Read::kClosed;
    const double left = std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) return Read::kTimeout;
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, Millis(left));
    if (r < 0 && errno == EINTR) continue;
    if (r == 0) return Read::kTimeout;
    char buf[8192];
    const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n <= 0) {
      Close();
      return Read::kClosed;
    }
    buffer_.append(buf, static_cast<size_t>(n));
  }
}

Listener::~Listener() { Close(); }

void Listener::Close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool Listener::Listen(int port, std::string* error) {
  Close();
  fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) {
    *error = std::string("cannot create a socket: ") + std::strerror(errno);
    return false;
  }
  const int one = 1;
  setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);  // 127.0.0.1 only
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    const int e = errno;
    Close();
    *error = "cannot listen on 127.0.0.1:" + std::to_string(port) + " (" + std::strerror(e) + ")" +
             (e == EADDRINUSE ? "; the port is in use: choose another with --port" : "");
    return false;
  }
  if (::listen(fd_, 4) != 0) {
    *error = std::string("cannot listen: ") + std::strerror(errno);
    Close();
    return false;
  }
  socklen_t len = sizeof addr;
  getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
  return true;
}

int Listener::Accept(double timeout_s) {
  if (fd_ < 0) return -1;
  pollfd p{fd_, POLLIN, 0};
  if (::poll(&p, 1, Millis(timeout_s)) <= 0) return -1;
  const int fd = ::accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
  if (fd >= 0) {
    const int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  }
  return fd;
}

bool ParseTcpUrl(const std::string& url, std::string* host, int* port) {
  static const std::regex re(R"(^tcp://([A-Za-z0-9.\-]+):([0-9]{1,5})$)");
  std::smatch m;
  if (!std::regex_match(url, m, re)) return false;
  *host = m[1].str();
  *port = std::stoi(m[2].str());
  return *port > 0 && *port < 65536;
}

}  // namespace autocal::robot
