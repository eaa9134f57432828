#include "channel_table.hpp"

#include <pwd.h>
#include <sys/stat.h>
#include <sys/types.h>

#include <array>
#include <utility>

#include <fmt/format.h>

#include <cubed/shm/channel_watch.hpp>
#include <cubed/shm/controller_status.hpp>
#include <cubed/shm/motor_messages.hpp>
#include <cubed/shm/writer_view.hpp>

#include "controller_view.hpp"  // writer_word

namespace cubed::cubestat {
namespace {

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

// now minus a message's own time. A message written between the clock read and the channel's
// read is up to a read's length "younger" than now: that is age 0, not a negative age (seen
// under an emulator). A stamp further ahead is shown as it is: a clock to look at.
constexpr int64_t kReadRaceNs = 1'000'000;
int64_t age_of(int64_t now_ns, int64_t time_ns) {
  const int64_t age = now_ns - time_ns;
  return age < 0 && age > -kReadRaceNs ? 0 : age;
}

ChannelRow empty_row(std::string name, std::string kind, std::string role) {
  ChannelRow r;
  r.name = std::move(name);
  r.kind = std::move(kind);
  r.role = std::move(role);
  return r;
}

// One channel through the monitors' watch (shm/channel_watch.hpp): its writer by the one rule,
// a gone or stopped one's restarted successor (a new generation) followed.
template <class T>
struct Probe {
  Probe(std::string name_, std::string role_, std::vector<std::string> users)
      : role(std::move(role_)), watch(std::move(name_), std::move(users)) {}
  std::string role;
  shm::ChannelWatch<T> watch;
  uint64_t owner_generation = 0;  // the channel `owner` was read for
  std::string owner;
  RateMeter rate;

  ChannelRow look(int64_t now_ns) {
    const shm::ChannelView<T> seen = watch.read(now_ns);
    ChannelRow row = empty_row(watch.name(), kind_text(T::kChannelKind), role);
    const shm::ChannelReader<T>* reader = watch.reader();
    if (reader == nullptr) {
      row.refused = watch.refused();
      if (!row.refused.empty()) row.writer_user = owner_of(watch.name());
      return row;
    }
    const shm::ChannelHeader& h = reader->header();
    if (h.generation != owner_generation) {
      owner_generation = h.generation;
      owner = owner_of(watch.name());
    }
    row.present = true;
    row.writer_user = owner;
    row.writer_pid = seen.pid;
    row.writer = writer_word(seen.writer);
    row.messages = reader->sequence() / 2;  // the seqlock's counter advances by 2 per publish
    row.rate_hz = rate.update(row.messages, h.generation, now_ns);
    if (seen.last) row.age_ns = age_of(now_ns, seen.last->time_ns);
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
  shm::WriterWatch state_watch;
  std::optional<int64_t> state_newest_ns;  // of the newest sample read whole
  uint64_t state_generation = 0;          // the segment state_newest_ns is of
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
  if (h.generation != probes_->state_generation) {  // a restarted cubed: its samples, not the old one's
    probes_->state_generation = h.generation;
    probes_->state_newest_ns.reset();
  }
  shm::State s{};
  if (state_.read_state(s) == shm::ReadResult::ok) {
    state.messages = s.sample_seq;
    if (s.sample_seq != 0) probes_->state_newest_ns = s.publish_time_ns;
  }
  if (probes_->state_newest_ns) state.age_ns = age_of(now_ns, *probes_->state_newest_ns);
  state.writer = writer_word(probes_->state_watch.view(shm::writer_stamp(h), probes_->state_newest_ns, now_ns));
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
      const bool refused = !r.refused.empty();
      out.push_back(fmt::format("{:<23} {:<8} {:<21} {:<8} {:>8} {:>7}", cut_front(r.name, 23), r.kind,
                                refused ? cut(r.writer_user, 21) : "-", refused ? "REFUSED" : "absent", "-", "-"));
      continue;
    }
    const std::string writer = cut(fmt::format("{} ({})", r.writer_user, r.writer_pid), 21);
    const std::string rate = r.rate_hz ? fmt::format("{:.1f}", *r.rate_hz) : "-";
    const std::string age = r.age_ns ? fmt::format("{:.1f}", static_cast<double>(*r.age_ns) / 1e6) : "-";
    out.push_back(fmt::format("{:<23} {:<8} {:<21} {:<8} {:>8} {:>7}", cut_front(r.name, 23), r.kind, writer, r.writer, rate, age));
  }
  for (const ChannelRow& r : rows)
    if (!r.present && !r.refused.empty()) out.push_back("refused: " + r.refused);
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
    j["writer"] = r.present ? r.writer : (r.refused.empty() ? "absent" : "refused");
    j["refused"] = r.refused.empty() ? nlohmann::ordered_json() : nlohmann::ordered_json(r.refused);
    j["rate_hz"] = r.rate_hz ? nlohmann::ordered_json(*r.rate_hz) : nlohmann::ordered_json();
    j["age_ns"] = r.age_ns ? nlohmann::ordered_json(*r.age_ns) : nlohmann::ordered_json();
    j["messages"] = r.messages;
    a.push_back(std::move(j));
  }
  return a;
}

}  // namespace cubed::cubestat
