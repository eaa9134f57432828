#include "raw_ws_client.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <random>

namespace cubed::bridge::test {
namespace {

int64_t now_ms() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t{ts.tv_sec} * 1000 + ts.tv_nsec / 1'000'000;
}

}  // namespace

std::optional<DataMessage> decode_message_data(const WsMessage& m) {
  if (m.text || m.data.size() < 13 || static_cast<uint8_t>(m.data[0]) != 0x01) return std::nullopt;
  DataMessage d;
  for (int i = 0; i < 4; ++i) d.subscription_id |= uint32_t{static_cast<uint8_t>(m.data[1 + i])} << (8 * i);
  for (int i = 0; i < 8; ++i) d.timestamp_ns |= uint64_t{static_cast<uint8_t>(m.data[5 + i])} << (8 * i);
  d.payload = m.data.substr(13);
  return d;
}

RawWsClient::RawWsClient(const std::string& url, int receive_buffer) {
  const std::string prefix = "ws://";
  const std::size_t colon = url.rfind(':');
  if (url.rfind(prefix, 0) != 0 || colon == std::string::npos || colon < prefix.size())
    throw std::runtime_error("not ws://ADDRESS:PORT: " + url);
  const std::string host = url.substr(prefix.size(), colon - prefix.size());
  const int port = std::stoi(url.substr(colon + 1));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  if (::inet_pton(AF_INET, host.c_str(), &addr.sin_addr) != 1) throw std::runtime_error("not an IPv4 address: " + host);
  fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error("socket: " + std::string(std::strerror(errno)));
  if (receive_buffer > 0) ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receive_buffer, sizeof receive_buffer);
  const int one = 1;
  ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error("connect " + url + ": " + why);
  }
  const std::string request = "GET / HTTP/1.1\r\nHost: " + host + ":" + std::to_string(port) +
                              "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                              "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
                              "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n";
  if (::send(fd_, request.data(), request.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(request.size())) {
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error("sending the upgrade request failed");
  }
  const int64_t end = now_ms() + 5000;
  std::size_t header_end;
  while ((header_end = in_.find("\r\n\r\n")) == std::string::npos) {
    const int64_t left = end - now_ms();
    if (left <= 0 || !fill(static_cast<int>(left))) {
      ::close(fd_);
      fd_ = -1;
      throw std::runtime_error("no upgrade response within 5 s: " + in_.substr(0, 200));
    }
  }
  const std::string status = in_.substr(0, in_.find("\r\n"));
  if (status.find(" 101 ") == std::string::npos) {
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error("upgrade refused: " + status);
  }
  in_.erase(0, header_end + 4);
}

RawWsClient::~RawWsClient() {
  if (fd_ >= 0) ::close(fd_);
}

void RawWsClient::shutdown() noexcept {
  if (fd_ >= 0) ::shutdown(fd_, SHUT_RDWR);
}

bool RawWsClient::fill(int timeout_ms) {
  pollfd p{fd_, POLLIN, 0};
  const int n = ::poll(&p, 1, timeout_ms);
  if (n == 0) return false;
  if (n < 0) return errno == EINTR ? false : throw WsClosed(std::string("poll: ") + std::strerror(errno));
  char buf[65536];
  const ssize_t got = ::recv(fd_, buf, sizeof buf, 0);
  if (got == 0) throw WsClosed("the server closed the TCP connection");
  if (got < 0) {
    if (errno == EINTR || errno == EAGAIN) return false;
    throw WsClosed(std::string("recv: ") + std::strerror(errno));
  }
  in_.append(buf, static_cast<std::size_t>(got));
  return true;
}

bool RawWsClient::send_frame(uint8_t opcode, std::string_view payload) {
  static thread_local std::mt19937 random{std::random_device{}()};
  std::string frame;
  frame.reserve(payload.size() + 14);
  frame.push_back(static_cast<char>(0x80 | opcode));
  const std::size_t n = payload.size();
  if (n < 126) {
    frame.push_back(static_cast<char>(0x80 | n));
  } else if (n <= 0xffff) {
    frame.push_back(static_cast<char>(0x80 | 126));
    frame.push_back(static_cast<char>(n >> 8));
    frame.push_back(static_cast<char>(n & 0xff));
  } else {
    frame.push_back(static_cast<char>(0x80 | 127));
    for (int i = 7; i >= 0; --i) frame.push_back(static_cast<char>((uint64_t{n} >> (8 * i)) & 0xff));
  }
  uint8_t mask[4];
  for (uint8_t& m : mask) m = static_cast<uint8_t>(random());
  frame.append(reinterpret_cast<const char*>(mask), 4);
  for (std::size_t i = 0; i < n; ++i) frame.push_back(static_cast<char>(payload[i] ^ mask[i % 4]));
  std::size_t sent = 0;
  while (sent < frame.size()) {
    const ssize_t k = ::send(fd_, frame.data() + sent, frame.size() - sent, MSG_NOSIGNAL);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    sent += static_cast<std::size_t>(k);
  }
  return true;
}

bool RawWsClient::send_text(std::string_view payload) { return send_frame(0x1, payload); }

std::optional<WsMessage> RawWsClient::read(int timeout_ms) {
  const int64_t end = now_ms() + timeout_ms;
  WsMessage message;
  bool started = false;
  for (;;) {
    // One whole frame in in_?
    if (in_.size() >= 2) {
      const auto b0 = static_cast<uint8_t>(in_[0]);
      const auto b1 = static_cast<uint8_t>(in_[1]);
      std::size_t header = 2;
      uint64_t length = b1 & 0x7f;
      if (length == 126) {
        header = 4;
        if (in_.size() >= header) length = (uint64_t{static_cast<uint8_t>(in_[2])} << 8) | static_cast<uint8_t>(in_[3]);
      } else if (length == 127) {
        header = 10;
        if (in_.size() >= header) {
          length = 0;
          for (int i = 0; i < 8; ++i) length = (length << 8) | static_cast<uint8_t>(in_[2 + i]);
        }
      }
      if ((b1 & 0x80) != 0) throw WsClosed("the server sent a masked frame");
      if (in_.size() >= header && in_.size() - header >= length) {
        const uint8_t opcode = b0 & 0x0f;
        const bool fin = (b0 & 0x80) != 0;
        std::string payload = in_.substr(header, length);
        in_.erase(0, header + length);
        if (opcode == 0x8) throw WsClosed("the server sent a close frame");
        if (opcode == 0x9) {
          (void)send_frame(0xA, payload);
          continue;
        }
        if (opcode == 0xA) continue;
        if (opcode == 0x1 || opcode == 0x2) {
          message.text = opcode == 0x1;
          message.data = std::move(payload);
          started = true;
        } else if (opcode == 0x0 && started) {
          message.data += payload;
        }
        if (fin && started) return message;
        continue;
      }
    }
    const int64_t left = end - now_ms();
    if (left <= 0) return std::nullopt;
    (void)fill(static_cast<int>(left));
  }
}

}  // namespace cubed::bridge::test
