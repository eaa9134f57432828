#include "segment_source.hpp"

#include <utility>

#include <cubed/shm/segment_error.hpp>

namespace cubed::topics {
namespace {

std::shared_ptr<const std::string> dump(const nlohmann::ordered_json& j) {
  return std::make_shared<const std::string>(j.dump());
}

}  // namespace

SegmentSource::SegmentSource(SourceNames names, std::function<void(const std::string&)> on_event)
    : names_(std::move(names)),
      on_event_(std::move(on_event)),
      controller_(names_.controller),
      command_(names_.command),
      report_(names_.motor) {}

void SegmentSource::open_or_reopen(int64_t now_ns) {
  if (now_ns < next_look_ns_) return;
  next_look_ns_ = now_ns + shm::kNsPerSecond;
  try {
    if (!reader_) {
      reader_.emplace(shm::SegmentReader::open(names_.state, names_.writer_user));
      cursor_.emplace(reader_->ring_cursor());  // from the next sample on
      said_waiting_ = false;
      on_event_("state segment " + names_.state + " mapped read-only (writer pid " +
                std::to_string(reader_->header().writer_pid) + ")");
    } else if (reader_->generation_changed()) {
      // A restarted cubed: the cursor notices the new generation and starts at its sample 1.
      reader_->reopen();
      newest_publish_ns_.reset();
      ++counters_.segment_reopens;
      on_event_("state segment " + names_.state + " replaced by a restarted cubed: mapped the new one");
    }
  } catch (const shm::SegmentError& e) {
    if (!said_waiting_) on_event_(std::string(e.what()) + "; looking again every second");
    said_waiting_ = true;
  }
}

void SegmentSource::read_ring(std::vector<Message>& out) {
  shm::State state{};
  if (reader_->read_state(state) == shm::ReadResult::ok) {
    missed_edges_ = state.missed_edges;
    if (state.sample_seq != 0) newest_publish_ns_ = state.publish_time_ns;
  }
  shm::RingSample s{};
  for (;;) {
    const shm::RingNext n = cursor_->next(s);
    if (n.status == shm::RingStatus::none_yet) break;
    if (n.status == shm::RingStatus::lost) {
      counters_.ring_lost += n.lost;
      continue;
    }
    ++counters_.samples_read;
    out.push_back({kStateChannel, static_cast<uint64_t>(s.state.edge_time_ns), dump(state_payload(s, missed_edges_)),
                   s.state.sample_seq});
  }
}

void SegmentSource::read_controller(int64_t now_ns, std::vector<Message>& out) {
  ControllerInputs in;
  in.now_ns = now_ns;
  in.status = controller_.read(now_ns);
  in.command = command_.read(now_ns);
  in.report = report_.read(now_ns);
  // A live controller: each new status (it writes one every cycle). Not live (none, late,
  // gone, stopped): at once when that changes, then once a second.
  const bool changed = in.status.writer != last_controller_writer_ || in.status.pid != last_controller_pid_;
  const bool live = in.status.live();
  if (live) {
    if (!changed && in.status.last->seq == last_controller_seq_) return;
    last_controller_seq_ = in.status.last->seq;
  } else {
    if (!changed && now_ns < next_idle_controller_ns_) return;
    next_idle_controller_ns_ = now_ns + shm::kNsPerSecond;
  }
  last_controller_writer_ = in.status.writer;
  last_controller_pid_ = in.status.pid;
  const int64_t t = live ? in.status.last->time_ns : now_ns;
  out.push_back({kControllerChannel, static_cast<uint64_t>(t), dump(controller_payload(in))});
}

WriterView SegmentSource::state_writer(int64_t now_ns) noexcept {
  return state_watch_.view(shm::writer_stamp(reader_->header()), newest_publish_ns_, now_ns);
}

void SegmentSource::poll(int64_t now_ns, const BridgeCounters& server, std::vector<Message>& out) {
  // A writer that stopped or went quiet may have been restarted under the same name.
  if (!reader_) {
    open_or_reopen(now_ns);
  } else if (const shm::Liveness l = reader_->liveness(now_ns).liveness;
             l != shm::Liveness::running && l != shm::Liveness::starting) {
    open_or_reopen(now_ns);
  }
  read_controller(now_ns, out);
  if (!reader_) return;
  read_ring(out);

  shm::Stats stats{};
  if (reader_->read_stats(stats) == shm::ReadResult::ok) {
    last_stats_ = stats;
    if (stats.window_start_ns != last_window_ns_ && stats.last_second[shm::kPeriod].count > 0) {
      last_window_ns_ = stats.window_start_ns;
      // Stamped at the window's end: the second these figures describe has just closed.
      out.push_back({kJitterChannel, stats.window_start_ns + static_cast<uint64_t>(shm::kNsPerSecond),
                     dump(jitter_payload(stats))});
    }
  }
  // The status comes every second whatever the stats do: a cubed that died in the middle of
  // writing them must still be shown gone (with the counters last read whole).
  if (now_ns >= next_status_ns_) {
    next_status_ns_ = now_ns + shm::kNsPerSecond;
    BridgeCounters c = server;
    c.samples_read = counters_.samples_read;
    c.ring_lost = counters_.ring_lost;
    c.segment_reopens = counters_.segment_reopens;
    const shm::LivenessReport live = reader_->liveness(now_ns);
    out.push_back({kStatusChannel, static_cast<uint64_t>(now_ns),
                   dump(status_payload(last_stats_, live, state_writer(now_ns), reader_->header().flags, c))});
  }
}

}  // namespace cubed::topics
