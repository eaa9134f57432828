#include "channel_table.hpp"

#include <pwd.h>
#include <sys/stat.h>
#include <sys/types.h>

#include <array>
#include <utility>

#include <fmt/format.h>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/controller_status.hpp>
#include <cubed/shm/motor_messages.hpp>
#include <cubed/shm/segment_error.hpp>
#include <cubed/shm/writer_process.hpp>


namespace cubed::cubestat {
namespace {

constexpr int64_t kSlowEveryNs = 1'000'000'000;  // syscalls (open, stat, /proc) at most 1/s

// The owner of a shared-memory object, by name ("/cubed" -> /dev/shm/cubed, shm_overview(7)).
std::string owner_of(const std::string& shm_name) {
  struct stat st {};
  if (::stat(("/dev/shm" + shm_name).c_str(), &st) != 0) return "?";
  std::array<char, 1024> buf{};
  passwd pw{};
  passwd* found = nullptr;
  if (::getpwuid_r(st.st_uid, &pw, buf.data(), buf.size(), &found) == 0 && found != nullptr) return found->pw_name;
  return std::to_string(st.st_uid);
}

std::string kind_text(uint64_t kind) {
  std::string s;
  for (int i = 0; i < 8; ++i) s += static_cast<char>((kind >> (8 * i)) & 0xff);
  return s;
}

// Rate since the previous look from a counter of publishes; none across a restart (the count
// starts again) or on the first look.
struct RateMeter {
  uint64_t last_count = 0, last_generation = 0;
  int64_t last_ns = 0;
  std::optional<double> update(uint64_t count, uint64_t generation, int64_t now_ns) {
    std::optional<double> rate;
    if (last_ns != 0 && generation == last_generation && count >= last_count && now_ns > last_ns)
      rate = static_cast<double>(count - last_count) * 1e9 / static_cast<double>(now_ns - last_ns);
    last_count = count;
    last_generation = generation;
    last_ns = now_ns;
    return rate;
  }
};

// Whether the writer's pid lives, asked at most once per second, and at once for a new writer
// (another pid or creation time: a restart), so no verdict on one writer is shown for the next.
struct LivenessCache {
  int64_t next_ns = 0;
  int64_t pid = 0, created_ns = 0;
  bool alive = true;
  bool update(int64_t writer_pid, int64_t writer_created_ns, int64_t now_ns) {
    if (now_ns >= next_ns || writer_pid != pid || writer_created_ns != created_ns) {
      next_ns = now_ns + kSlowEveryNs;
      pid = writer_pid;
      created_ns = writer_created_ns;
      alive = shm::alive_since(static_cast<pid_t>(pid), created_ns);
    }
    return alive;
  }
};

std::string writer_word(shm::WriterState state, bool alive) {
  if (state == shm::WriterState::stopped) return "stopped";
  if (!alive) return "gone";
  return state == shm::WriterState::starting ? "starting" : "running";
}

ChannelRow empty_row(std::string name, std::string kind, std::string role) {
  ChannelRow r;
  r.name = std::move(name);
  r.kind = std::move(kind);
  r.role = std::move(role);
  return r;
}

template <class T>
struct Probe {
  Probe(std::string name_, std::string role_, std::vector<std::string> users_)
      : name(std::move(name_)), role(std::move(role_)), users(std::move(users_)) {}
  std::string name, role;
  std::vector<std::string> users;  // the writer users trusted, tried in order
  std::optional<shm::ChannelReader<T>> reader;
  std::string owner;
  int64_t next_open_ns = 0;
  RateMeter rate;
  LivenessCache liveness;

  ChannelRow look(int64_t now_ns) {
    // Absent, stopped or gone (kill -9 leaves a channel "running" for ever): a restarted writer
    // made a new channel under the name, with a new generation.
    const bool looking = !reader || reader->writer_state() == shm::WriterState::stopped ||
                         !liveness.update(reader->header().writer_pid, reader->header().created_time_ns, now_ns);
    if (looking && now_ns >= next_open_ns) {
      next_open_ns = now_ns + kSlowEveryNs;
      for (const std::string& user : users) {
        try {
          shm::ChannelReader<T> found = shm::ChannelReader<T>::open(name, user);
          if (!reader || found.header().generation != reader->header().generation) {
            reader = std::move(found);
            owner = owner_of(name);
          }
          break;
        } catch (const shm::SegmentError&) {
          // Absent, or not written by this user: try the next; the old channel (if any) stays
          // shown as what it is (stopped, gone), else absent.
        }
      }
    }
    ChannelRow row = empty_row(name, kind_text(T::kChannelKind), role);
    if (!reader) return row;
    const shm::ChannelHeader& h = reader->header();
    row.present = true;
    row.writer_user = owner;
    row.writer_pid = h.writer_pid;
    const auto state = static_cast<shm::WriterState>(h.writer_state.load(std::memory_order_acquire));
    row.writer = writer_word(state, liveness.update(h.writer_pid, h.created_time_ns, now_ns));
    row.messages = reader->sequence() / 2;  // the seqlock's counter advances by 2 per publish
    row.rate_hz = rate.update(row.messages, h.generation, now_ns);
    T message{};
    if (reader->read(message) == shm::ReadResult::ok && message.seq != 0) row.age_ns = now_ns - message.time_ns;
    return row;
  }
};

}  // namespace

struct ChannelTable::Probes {
  Probes(const std::string& n, const std::string& writer_user)
      : command(n + ".command", "the controller's motor command", {shm::kControllerUser}),
        motor(n + ".motor", "the motor driver's report", {shm::kControllerUser, writer_user}),
        controller(n + ".controller", "the controller's status", {shm::kControllerUser}) {}
  Probe<shm::MotorCommand> command;
  Probe<shm::MotorReport> motor;
  Probe<shm::ControllerStatus> controller;
  std::string state_owner;
  RateMeter state_rate;
  LivenessCache state_liveness;
};

ChannelTable::ChannelTable(const shm::SegmentReader& state, std::string segment_writer_user)
    : state_(state), writer_user_(std::move(segment_writer_user)),
      probes_(std::make_unique<Probes>(state_.name(), writer_user_)) {}

ChannelTable::~ChannelTable() = default;

std::vector<ChannelRow> ChannelTable::look(int64_t now_ns) {
  ChannelRow state = empty_row(state_.name(), "state", "the estimator's state (cubed)");
  const shm::Header& h = state_.header();
  if (probes_->state_owner.empty()) probes_->state_owner = owner_of(state_.name());
  state.present = true;
  state.writer_user = probes_->state_owner;
  state.writer_pid = h.writer_pid;
  state.writer = writer_word(state_.writer_state(), probes_->state_liveness.update(h.writer_pid, h.created_time_ns, now_ns));
  shm::State s{};
  if (state_.read_state(s) == shm::ReadResult::ok) {
    state.messages = s.sample_seq;
    if (s.sample_seq != 0) state.age_ns = now_ns - s.publish_time_ns;
  }
  state.rate_hz = probes_->state_rate.update(state.messages, h.generation, now_ns);
  return {state, probes_->command.look(now_ns), probes_->motor.look(now_ns), probes_->controller.look(now_ns)};
}

std::vector<std::string> channel_lines(const std::vector<ChannelRow>& rows) {
  // 24 + 9 + 22 + 9 + 9 + 7 = 80 columns at most; a longer name or user is cut, not wrapped:
  // a name loses its beginning (the suffix tells the channels apart), a writer its end.
  const auto cut = [](const std::string& s, std::size_t n) { return s.size() <= n ? s : s.substr(0, n - 1) + "~"; };
  const auto cut_front = [](const std::string& s, std::size_t n) {
    return s.size() <= n ? s : "~" + s.substr(s.size() - (n - 1));
  };
  std::vector<std::string> out;
  out.push_back(fmt::format("{:<23} {:<8} {:<21} {:<8} {:>8} {:>7}", "channel", "kind", "writer (pid)", "state",
                            "rate Hz", "age ms"));
  for (const ChannelRow& r : rows) {
    if (!r.present) {
      out.push_back(fmt::format("{:<23} {:<8} {:<21} {:<8} {:>8} {:>7}", cut_front(r.name, 23), r.kind, "-", "absent", "-", "-"));
      continue;
    }
    const std::string writer = cut(fmt::format("{} ({})", r.writer_user, r.writer_pid), 21);
    const std::string rate = r.rate_hz ? fmt::format("{:.1f}", *r.rate_hz) : "-";
    const std::string age = r.age_ns ? fmt::format("{:.1f}", static_cast<double>(*r.age_ns) / 1e6) : "-";
    out.push_back(fmt::format("{:<23} {:<8} {:<21} {:<8} {:>8} {:>7}", cut_front(r.name, 23), r.kind, writer, r.writer, rate, age));
  }
  return out;
}

nlohmann::ordered_json channels_json(const std::vector<ChannelRow>& rows) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const ChannelRow& r : rows) {
    nlohmann::ordered_json j;
    j["name"] = r.name;
    j["kind"] = r.kind;
    j["carries"] = r.role;
    j["present"] = r.present;
    j["writer_user"] = r.present ? nlohmann::ordered_json(r.writer_user) : nlohmann::ordered_json();
    j["writer_pid"] = r.present ? nlohmann::ordered_json(r.writer_pid) : nlohmann::ordered_json();
    j["writer"] = r.present ? r.writer : "absent";
    j["rate_hz"] = r.rate_hz ? nlohmann::ordered_json(*r.rate_hz) : nlohmann::ordered_json();
    j["age_ns"] = r.age_ns ? nlohmann::ordered_json(*r.age_ns) : nlohmann::ordered_json();
    j["messages"] = r.messages;
    a.push_back(std::move(j));
  }
  return a;
}

}  // namespace cubed::cubestat
