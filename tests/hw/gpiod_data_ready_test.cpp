// The libgpiod data-ready backend, its own sources compiled against a double of the libgpiod C
// API the build found (fake_gpiod_v1.cpp or fake_gpiod_v2.cpp; the same tests for both):
// chip lookup by path, name, number and label; the request; edges with the kernel's
// timestamps; skipped, lost and overflowed edges (where uAPI v1 and v2 differ, kFullQueueDrops
// says how); errors that name the chip, the line and the cause; a stop signal that ends the
// wait; a wait that allocates nothing. No GPIO chip needed.
#include "hw/gpiod_data_ready.hpp"

#include <pthread.h>
#include <signal.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include <cubed/shm/clock.hpp>

#include "alloc_counter.hpp"
#include "fake_gpiod.hpp"
#include "hw/gpio_chip_spec.hpp"
#include "hw/gpiod_chip.hpp"

namespace cubed::hw {
namespace {

namespace fake = cubed::test::fake_gpiod;

constexpr int64_t kPeriodNs = 5'000'000;

const std::vector<fake::Chip> kPi4Chips = {{"/dev/gpiochip0", "gpiochip0", "pinctrl-bcm2711", 58},
                                           {"/dev/gpiochip1", "gpiochip1", "raspberrypi-exp-gpio", 8}};

TEST(GpioChipSpec, PathNameNumberAndLabel) {
  EXPECT_EQ(parse_gpio_chip_spec("/dev/gpiochip4").by, GpioChipSpec::By::path);
  EXPECT_EQ(parse_gpio_chip_spec("gpiochip0").by, GpioChipSpec::By::name);
  EXPECT_EQ(parse_gpio_chip_spec("4").by, GpioChipSpec::By::number);
  EXPECT_EQ(parse_gpio_chip_spec("pinctrl-rp1").by, GpioChipSpec::By::label);
  EXPECT_EQ(parse_gpio_chip_spec("gpiochip").by, GpioChipSpec::By::label) << "no number: not a name";
  EXPECT_EQ(parse_gpio_chip_spec("gpiochip0x").by, GpioChipSpec::By::label);
  EXPECT_EQ(parse_gpio_chip_spec("pinctrl-rp1").describe(), "label 'pinctrl-rp1'");
  EXPECT_EQ(parse_gpio_chip_spec("/dev/gpiochip4").text, "/dev/gpiochip4");
  EXPECT_THROW(parse_gpio_chip_spec(""), std::invalid_argument);
}

std::string open_error(const GpioDataReadyParams& p) {
  try {
    GpiodDataReady dr(p);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

int64_t since_ns(int64_t t0) { return shm::monotonic_ns() - t0; }

TEST(GpiodDataReady, OpensTheChipHoweverItIsNamedAndRequestsRisingEdges) {
  for (const char* chip : {"/dev/gpiochip0", "gpiochip0", "0", "pinctrl-bcm2711"}) {
    fake::reset(kPi4Chips);
    {
      GpiodDataReady dr({chip, 17, "cubed", kPeriodNs});
      EXPECT_STREQ(dr.name(), "gpiochip0:17") << chip;
      EXPECT_EQ(fake::record().requests, 1) << chip;
      EXPECT_EQ(fake::record().offset, 17u);
      EXPECT_EQ(fake::record().consumer, "cubed");
    }
    EXPECT_EQ(fake::record().releases, 1) << chip << ": the line is released";
    EXPECT_EQ(fake::record().chips_open, 0) << chip << ": and the chip closed";
    EXPECT_EQ(fake::record().objects_alive, 0) << chip << ": and every other libgpiod object freed";
  }
}

TEST(GpiodDataReady, RequestsAnInputForRisingEdgesStampedWithClockMonotonic) {
  fake::reset(kPi4Chips);
  GpiodDataReady dr({"gpiochip0", 17, "cubed-test", kPeriodNs});
  const fake::Record& r = fake::record();
  EXPECT_EQ(r.requests, 1);
  EXPECT_EQ(r.offset, 17u);
  EXPECT_EQ(r.consumer, "cubed-test");
  EXPECT_EQ(r.direction, fake::Direction::input);
  EXPECT_EQ(r.edge, fake::EdgeDetection::rising);
  EXPECT_FALSE(r.active_low) << "rising is the physical edge";
  EXPECT_EQ(r.event_clock, fake::EventClock::monotonic);
  EXPECT_TRUE(r.event_clock_explicit) << "chosen, not left to a default: the loop compares with CLOCK_MONOTONIC";
  EXPECT_EQ(r.configs_alive, 0) << "the settings and configs are freed once the request is made";
}

TEST(GpiodDataReady, ALineAlreadyRequestedIsBusy) {
  fake::reset(kPi4Chips);
  GpiodDataReady first({"gpiochip0", 17, "cubed", kPeriodNs});
  EXPECT_EQ(open_error({"gpiochip0", 17, "cubed"}),
            "data-ready: cannot request gpiochip0:17 for rising edges: Device or resource busy (in use by another "
            "process? see gpioinfo)");
  EXPECT_EQ(open_error({"gpiochip0", 18, "cubed"}), "") << "another line of the chip is free";
}

TEST(GpiodDataReady, TheWaitAllocatesNothingAndTheEventBufferComesOnce) {
  fake::reset(kPi4Chips);
  GpiodDataReady dr({"gpiochip0", 17, "cubed", kPeriodNs});
  const int buffers = fake::record().event_buffers_new;
  // libgpiod 2: one edge event buffer, as deep as the kernel's queue; 1.6 reads into the
  // backend's own array and has no such object.
  EXPECT_EQ(buffers, fake::kApi == 2 ? 1 : 0);
  if (fake::kApi == 2) {
    EXPECT_EQ(fake::record().event_buffer_capacity, 16u);
  }
  ASSERT_EQ(dr.wait(4 * kPeriodNs).kind, Edge::Kind::edge);
  test::reset_allocation_counts();
  int edges = 0;
  test::count_allocations_on_this_thread(true);
  for (int i = 0; i < 40; ++i) edges += dr.wait(4 * kPeriodNs).kind == Edge::Kind::edge ? 1 : 0;
  test::count_allocations_on_this_thread(false);
  EXPECT_EQ(edges, 40);
  EXPECT_EQ(fake::record().event_buffers_new, buffers) << "no buffer a wait";
  EXPECT_EQ(test::allocation_counts().total_allocations(), 0u) << "the wait allocated";
  EXPECT_EQ(test::allocation_counts().frees, 0u) << "the wait freed memory";
}

TEST(GpiodChip, SaysWhichLibgpiodItRunsAgainst) { EXPECT_STREQ(gpiod_library_version(), fake::kVersion); }

TEST(GpiodDataReady, EdgesCarryTheKernelsTimestampsOneAPeriodApart) {
  fake::reset(kPi4Chips);
  GpiodDataReady dr({"pinctrl-bcm2711", 17, "cubed", kPeriodNs});
  int64_t previous = 0;
  for (int i = 0; i < 20; ++i) {
    const Edge e = dr.wait(4 * kPeriodNs);
    ASSERT_EQ(e.kind, Edge::Kind::edge) << i;
    EXPECT_EQ(e.edge_time_ns % kPeriodNs, 0) << "the edge's own time, not the wake-up's";
    EXPECT_LE(e.edge_time_ns, shm::monotonic_ns());
    if (previous != 0) {
      EXPECT_EQ(e.edge_time_ns - previous, (1 + int64_t{e.skipped}) * kPeriodNs) << "one edge a period, none lost";
    }
    previous = e.edge_time_ns;
  }
  EXPECT_EQ(dr.lost_edges(), 0u);
}

TEST(GpiodDataReady, ALateReaderGetsTheNewestEdgeAndTheOlderOnesAsSkipped) {
  fake::reset(kPi4Chips);
  GpiodDataReady dr({"gpiochip0", 17, "cubed", kPeriodNs});
  ASSERT_EQ(dr.wait(4 * kPeriodNs).kind, Edge::Kind::edge);
  std::this_thread::sleep_for(std::chrono::nanoseconds(4 * kPeriodNs + kPeriodNs / 2));
  const int64_t now = shm::monotonic_ns();
  const Edge e = dr.wait(4 * kPeriodNs);
  ASSERT_EQ(e.kind, Edge::Kind::edge);
  EXPECT_GE(e.skipped, 3u) << "at least 4 edges queued while the reader slept";
  EXPECT_LT(now - e.edge_time_ns, 2 * kPeriodNs) << "the newest of them";
  EXPECT_EQ(dr.lost_edges(), 0u) << "skipped edges were queued: none lost";
}

TEST(GpiodDataReady, EdgesThatNeverReachTheQueueAreCountedLostFromTheGaps) {
  fake::Options o;
  o.drop_every_nth = 4;
  fake::reset(kPi4Chips, o);
  GpiodDataReady dr({"gpiochip0", 17, "cubed", kPeriodNs});
  int64_t first = 0, last = 0;
  uint64_t returned = 0, skipped = 0;
  for (int i = 0; i < 24; ++i) {
    const Edge e = dr.wait(4 * kPeriodNs);
    ASSERT_EQ(e.kind, Edge::Kind::edge);
    if (first == 0) first = e.edge_time_ns;
    last = e.edge_time_ns;
    ++returned;
    if (i > 0) skipped += e.skipped;
  }
  // Every period between the first and the last edge is an edge returned, skipped, or lost.
  const auto periods = static_cast<uint64_t>((last - first) / kPeriodNs) + 1;
  EXPECT_EQ(dr.lost_edges(), periods - returned - skipped);
  EXPECT_GE(dr.lost_edges(), 4u) << "one in four never reached the queue";
}

TEST(GpiodDataReady, AFullKernelQueueDropsEdgesAndTheGapCountsThem) {
  fake::reset(kPi4Chips);
  GpiodDataReady dr({"gpiochip0", 17, "cubed", kPeriodNs});
  ASSERT_EQ(dr.wait(4 * kPeriodNs).kind, Edge::Kind::edge);
  std::this_thread::sleep_for(std::chrono::nanoseconds(24 * kPeriodNs));  // ~24 edges, queue of 16
  const int64_t before = shm::monotonic_ns();
  const Edge late = dr.wait(4 * kPeriodNs);
  ASSERT_EQ(late.kind, Edge::Kind::edge);
  EXPECT_EQ(late.skipped, 15u) << "the queue held 16";
  EXPECT_GE(fake::record().queue_overflows, 4u) << "the full queue dropped edges";
  if (fake::kFullQueueDrops == fake::FullQueueDrops::newest) {
    // uAPI v1 (libgpiod 1.6): the newer edges were dropped, so the newest one queued is old,
    // and only the gap to the next edge counts the dropped ones.
    EXPECT_LE(late.edge_time_ns, before - 4 * kPeriodNs) << "v1 keeps the oldest 16";
    EXPECT_EQ(dr.lost_edges(), 0u) << "not counted before the next edge";
  } else {
    // uAPI v2 (libgpiod 2): the oldest made room, so the edge returned is the latest, and the
    // gap back to the previous one already counts the dropped ones.
    EXPECT_GT(late.edge_time_ns, before - 2 * kPeriodNs) << "v2 keeps the newest 16";
    EXPECT_EQ(dr.lost_edges(), fake::record().queue_overflows) << "counted at once";
  }
  const Edge next = dr.wait(4 * kPeriodNs);
  ASSERT_EQ(next.kind, Edge::Kind::edge);
  EXPECT_EQ(dr.lost_edges(), fake::record().queue_overflows) << "either way the gaps count every dropped edge";
}

TEST(GpiodDataReady, NoEdgeWithinTheTimeoutIsATimeout) {
  fake::Options o;
  o.line_toggles = false;  // nothing arrives during the test
  fake::reset(kPi4Chips, o);
  GpiodDataReady dr({"gpiochip0", 17, "cubed", kPeriodNs});
  const int64_t t0 = shm::monotonic_ns();
  const Edge e = dr.wait(20'000'000);
  EXPECT_EQ(e.kind, Edge::Kind::timeout);
  EXPECT_GE(since_ns(t0), 20'000'000);
}

extern "C" void ignore_signal(int) {}

TEST(GpiodDataReady, AStopSignalEndsTheWaitAtOnce) {
  fake::Options o;
  o.line_toggles = false;
  fake::reset(kPi4Chips, o);
  struct sigaction sa {};
  sa.sa_handler = ignore_signal;
  sigaction(SIGUSR1, &sa, nullptr);
  // As cubed does: blocked in the thread, unblocked only during the wait.
  sigset_t usr1, before;
  sigemptyset(&usr1);
  sigaddset(&usr1, SIGUSR1);
  pthread_sigmask(SIG_BLOCK, &usr1, &before);
  sigset_t wait_mask = before;
  sigdelset(&wait_mask, SIGUSR1);
  GpiodDataReady dr({"gpiochip0", 17, "cubed", kPeriodNs});
  dr.set_wait_mask(wait_mask);
  const pthread_t self = pthread_self();
  std::thread signaller([self] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    pthread_kill(self, SIGUSR1);
  });
  const int64_t t0 = shm::monotonic_ns();
  const Edge e = dr.wait(5'000'000'000);
  const int64_t waited = since_ns(t0);
  signaller.join();
  pthread_sigmask(SIG_SETMASK, &before, nullptr);
  EXPECT_EQ(e.kind, Edge::Kind::error);
  EXPECT_EQ(e.error, EINTR);
  EXPECT_LT(waited, 2'000'000'000) << "not the 5 s timeout";
}

TEST(GpiodDataReady, ErrorsNameTheChipTheLineAndTheCauseAndLeakNothing) {
  fake::reset(kPi4Chips);
  EXPECT_EQ(open_error({"/dev/gpiochip9", 17, "cubed"}),
            "data-ready: cannot open GPIO chip by path /dev/gpiochip9: No such file or directory; available: "
            "gpiochip0 [pinctrl-bcm2711] (58 lines), gpiochip1 [raspberrypi-exp-gpio] (8 lines); is the user in "
            "group gpio?");
  EXPECT_NE(open_error({"pinctrl-rp1", 17, "cubed"}).find("by label 'pinctrl-rp1'"), std::string::npos);
  EXPECT_EQ(open_error({"gpiochip1", 17, "cubed"}),
            "data-ready: line 17 does not exist on gpiochip1 [raspberrypi-exp-gpio], which has 8 lines (0..7)");
  fake::Options busy;
  busy.request_errno = EBUSY;
  fake::reset(kPi4Chips, busy);
  EXPECT_EQ(open_error({"gpiochip0", 17, "cubed"}),
            "data-ready: cannot request gpiochip0:17 for rising edges: Device or resource busy (in use by another "
            "process? see gpioinfo)");
  EXPECT_EQ(fake::record().chips_open, 0) << "every failed open closed its chip";
  EXPECT_EQ(fake::record().objects_alive, 0) << "and freed what it allocated";
  fake::reset({});
  EXPECT_NE(open_error({"gpiochip0", 17, "cubed"}).find("available: none (no readable /dev/gpiochip*)"),
            std::string::npos);
}

}  // namespace
}  // namespace cubed::hw
