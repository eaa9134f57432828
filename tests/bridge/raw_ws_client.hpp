#pragma once
// A minimal WebSocket client (RFC 6455) over a plain POSIX socket, for the bridge's tests that
// must do what a well-behaved library would not: send oversized or malformed requests as fast
// as the socket takes them, stop reading while staying connected, shrink its receive buffer.
// The socket is the client's own, so one thread may send while another reads or discards raw
// bytes (recv on fd()). Speaks subprotocol foxglove.websocket.v1; frames it sends are masked.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace cubed::bridge::test {

struct WsClosed : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct WsMessage {
  bool text = false;
  std::string data;
};

// A Foxglove message-data frame (opcode 0x01): subscription id, timestamp, payload.
struct DataMessage {
  uint32_t subscription_id = 0;
  uint64_t timestamp_ns = 0;
  std::string payload;
};
[[nodiscard]] std::optional<DataMessage> decode_message_data(const WsMessage& m);

class RawWsClient {
 public:
  // url: "ws://ADDRESS:PORT" (IPv4). receive_buffer > 0: SO_RCVBUF before connecting (the
  // kernel then buffers little for a client that stops reading). Throws std::runtime_error if
  // the connection or the upgrade fails (the text names the HTTP status line).
  explicit RawWsClient(const std::string& url, int receive_buffer = 0);
  ~RawWsClient();
  RawWsClient(const RawWsClient&) = delete;
  RawWsClient& operator=(const RawWsClient&) = delete;

  // One text frame, blocking until the kernel took all of it; false if the connection failed.
  bool send_text(std::string_view payload);
  // The next data message within timeout_ms (pings answered, pongs skipped); nothing on
  // timeout. Throws WsClosed when the server closes or the connection fails.
  [[nodiscard]] std::optional<WsMessage> read(int timeout_ms);
  // Unblocks a send or read in another thread (the socket stays open until destruction).
  void shutdown() noexcept;
  [[nodiscard]] int fd() const noexcept { return fd_; }

 private:
  bool send_frame(uint8_t opcode, std::string_view payload);
  bool fill(int timeout_ms);  // more bytes into in_; false on timeout

  int fd_ = -1;
  std::string in_;  // bytes received and not yet parsed
};

}  // namespace cubed::bridge::test
