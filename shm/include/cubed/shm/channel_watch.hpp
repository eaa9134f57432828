#pragma once
// ChannelWatch<T>: a monitor's reading end of a Channel<T> (channel.hpp), its writer seen by the
// monitors' rule (writer_view.hpp). The channel may not exist yet, and its writer may die or
// restart: while there is none, or its writer is gone or stopped, the name is opened again at most
// once per kLookAgainEveryNs, and a new generation (a restarted writer) replaces the old one, whose
// last message is then forgotten. Each read() is a seqlock read; opening the name and looking at
// the writer's process are syscalls and allocate: for a monitor's poll (cubestat, cube-bridge),
// not for a real-time loop (that is ChannelFollower, channel_follower.hpp).
//
// T carries `seq` (0: nothing written) and `time_ns` (its own write time, CLOCK_MONOTONIC), as the
// motor messages and ControllerStatus do.
#include <cstdint>
#include <exception>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/segment_error.hpp>
#include <cubed/shm/writer_view.hpp>

namespace cubed::shm {

// A channel as one read() saw it.
template <class T>
struct ChannelView {
  std::optional<T> last;  // the newest message of the channel now mapped (kept while reads are busy)
  WriterView writer = WriterView::none;  // none also while there is no channel
  int64_t pid = 0;                       // the writer's, as its header says; 0 without a channel
  [[nodiscard]] bool live() const noexcept { return writer == WriterView::live && last.has_value(); }
};

template <class T>
class ChannelWatch {
 public:
  // writer_users: whom, besides root and this user, to trust as its writer (ChannelReader::open),
  // tried in order.
  explicit ChannelWatch(std::string name, std::vector<std::string> writer_users = {channel_writer_user<T>()})
      : name_(std::move(name)), writer_users_(std::move(writer_users)) {}

  [[nodiscard]] ChannelView<T> read(int64_t now_ns) {
    const bool looking = !reader_ || watch_.gone() || reader_->writer_state() == WriterState::stopped;
    if (looking && now_ns >= next_look_ns_) look(now_ns);
    ChannelView<T> v;
    if (!reader_) return v;
    const WriterStamp w = writer_stamp(reader_->header());
    v.pid = w.pid;
    T out{};
    if (reader_->read(out) == ReadResult::ok && out.seq != 0) last_ = out;
    v.last = last_;
    v.writer = watch_.view(w, last_ ? std::optional<int64_t>(last_->time_ns) : std::nullopt, now_ns);
    return v;
  }

  // The channel mapped now (its header, its sequence), or null while there is none.
  [[nodiscard]] const ChannelReader<T>* reader() const noexcept { return reader_ ? &*reader_ : nullptr; }
  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  // Why the last look mapped nothing although something has the name (another user's object, a
  // header out of range: SegmentError's words, naming the owner); "" when it found the channel
  // or nothing was there.
  [[nodiscard]] const std::string& refused() const noexcept { return refused_; }

 private:
  void look(int64_t now_ns) {
    next_look_ns_ = now_ns + kLookAgainEveryNs;
    std::string refused;
    for (const std::string& user : writer_users_) {
      try {
        ChannelReader<T> found = ChannelReader<T>::open(name_, user);
        if (!reader_ || found.header().generation != reader_->header().generation) {
          reader_.emplace(std::move(found));
          last_.reset();
          watch_ = WriterWatch{};
        }
        refused_.clear();
        return;
      } catch (const SegmentError& e) {
        // Absent, half-created, or not this user's: the next user; the old channel (if any)
        // stays shown as what it is (gone, stopped).
        if (e.cause() == SegmentError::Cause::invalid) refused = e.what();
      } catch (const std::exception& e) {
        refused = e.what();
      }
    }
    refused_ = refused;
  }

  std::string name_;
  std::vector<std::string> writer_users_;
  std::optional<ChannelReader<T>> reader_;
  std::optional<T> last_;
  WriterWatch watch_;
  int64_t next_look_ns_ = 0;
  std::string refused_;
};

}  // namespace cubed::shm
