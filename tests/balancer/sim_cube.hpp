// A stand-in for `cubed` in the balancer's closed-loop tests: every period it brings the
// simulated motor driver (sim::CommandedPlant, the code cubed runs) up to date and publishes
// the plant's true phi, phi_dot into a real state segment, flagged kValid. It bypasses the
// estimator on purpose: these tests judge the controller, the channels and the driver's
// watchdog; the estimator has its own tests.
#pragma once

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include <cubed/shm/clock.hpp>
#include <cubed/shm/writer.hpp>

#include "sim/commanded_plant.hpp"
#include "sim/cube_sim.hpp"
#include "sim/scenario.hpp"

namespace cubed::test {

class SimCube {
 public:
  static constexpr int64_t kPeriodNs = 5'000'000;

  SimCube(const std::string& state_name, const std::string& scenario)
      : segment_(shm::SegmentWriter::create(state_name, shm::WriterInfo{kPeriodNs, shm::kSimulated})) {
    sim::PlantParams p;
    sim::Plant plant(p);
    sim_ = std::make_unique<sim::CubeSimulator>(p, sim::SensorModelParams{}, sim::parse_scenario(scenario, plant, 1));
    const int64_t now = shm::monotonic_ns();
    sim_->anchor(now - now % kPeriodNs);
    driver_ = std::make_unique<sim::CommandedPlant>(
        *sim_, sim::CommandedPlantParams{state_name + ".command", state_name + ".motor", kPeriodNs});
  }

  // One period: driver update, then the state sample of that instant.
  void step(int64_t now_ns) {
    driver_->update(now_ns);
    const sim::Truth t = sim_->truth_at(now_ns);
    shm::State s{};
    s.sample_seq = ++seq_;
    s.edge_time_ns = now_ns;
    s.publish_time_ns = shm::monotonic_ns();
    s.phi = t.phi;
    s.phi_dot = t.phi_dot;
    s.status = shm::kValid | shm::kSensor1Ok | shm::kSensor2Ok;
    segment_.publish(s);
    if (seq_ == 1) segment_.set_running();
    last_truth_ = t;
  }

  // Runs on a thread at the period grid until stop; calls `each` after every step.
  template <class F>
  void run(const std::atomic<bool>& stop, F each) {
    int64_t next = shm::monotonic_ns();
    next -= next % kPeriodNs;
    while (!stop.load()) {
      next += kPeriodNs;
      const int64_t now = shm::monotonic_ns();
      if (next > now) std::this_thread::sleep_for(std::chrono::nanoseconds(next - now));
      step(shm::monotonic_ns());  // the driver stamps its report with the real time, as in cubed
      const int64_t published = shm::monotonic_ns();
      if (last_publish_ns_ != 0) max_gap_ns_ = std::max(max_gap_ns_, published - last_publish_ns_);
      last_publish_ns_ = published;
      each(*this);
    }
  }

  sim::CubeSimulator& simulator() { return *sim_; }
  sim::CommandedPlant& driver() { return *driver_; }
  const sim::Truth& truth() const { return last_truth_; }
  // The longest wall-clock gap between two publishes: above 2 periods the balancer rightly
  // faults (stale), and a run on a machine that cannot keep up says nothing about the controller.
  int64_t max_gap_ns() const { return max_gap_ns_; }
  // Why a run says nothing about the controller, or "" if it does: the balancer's first fault
  // was a late writer's, the state's (stale_state) or the wheel report's (wheel_report_stale:
  // this one thread writes both), and the cube itself had missed its period (the test then skips).
  std::string missed_its_period(bool first_fault_was_late) const {
    if (!first_fault_was_late || max_gap_ns_ <= 2 * kPeriodNs) return {};
    return "the simulated cube missed its period (gap " + std::to_string(static_cast<double>(max_gap_ns_) * 1e-6) +
           " ms > 10 ms) and the balancer rightly faulted: this machine cannot run the closed loop in real time "
           "(grant SCHED_FIFO)";
  }

 private:
  shm::SegmentWriter segment_;
  std::unique_ptr<sim::CubeSimulator> sim_;
  std::unique_ptr<sim::CommandedPlant> driver_;
  uint64_t seq_ = 0;
  sim::Truth last_truth_{};
  int64_t last_publish_ns_ = 0;
  int64_t max_gap_ns_ = 0;
};

// SCHED_FIFO for the calling thread, as cubed and cube-balancer run on the cube (their units);
// best effort: false where not permitted.
inline bool try_realtime(int priority) {
  const sched_param p{priority};
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
}

inline std::string unique_name(const char* what) {
  return std::string("/cubed.baltest.") + what + "." + std::to_string(::getpid());
}

}  // namespace cubed::test
