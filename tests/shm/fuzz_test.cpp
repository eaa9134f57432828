// A fuzz test of what a reader does with whatever it finds under a name: SegmentReader::open
// and ChannelReader::open on random and adversarial headers, sizes and payloads, then every
// read path on whatever they accept, with the payload rewritten under the reader meanwhile.
// Nothing may crash or read out of bounds (the ASan run of `make test` builds this too), and
// every refusal is a SegmentError naming the object and the field. Bounded in time:
// CUBED_FUZZ_SECONDS (default 3), then it reports how many cases it ran.
#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/clock.hpp>
#include <cubed/shm/motor_messages.hpp>
#include <cubed/shm/reader.hpp>
#include <cubed/shm/segment_error.hpp>
#include <cubed/shm/writer.hpp>

#include "test_names.hpp"

namespace cubed::shm::test {
namespace {

int64_t fuzz_budget_ns() {
  const char* s = std::getenv("CUBED_FUZZ_SECONDS");
  const double seconds = s != nullptr ? std::atof(s) : 3.0;
  return static_cast<int64_t>((seconds > 0 ? seconds : 3.0) * 1e9);
}

// What a refusal must name: one of these, for the object it names.
const std::vector<std::string> kSegmentFields = {
    "size is", "magic is", "not initialised", "ABI version is", "header size is", "State block size is",
    "Stats block size is", "Histograms block size is", "ring slot size is", "ring capacity is", "State offset is",
    "Stats offset is", "Histograms offset is", "ring offset is", "total size in header is", "segment size is",
    "writer_pid is", "generation is", "period_ns is", "writer_state is"};
const std::vector<std::string> kChannelFields = {
    "size is", "magic is", "not initialised", "channel ABI version is", "carries", "payload version is",
    "header size is", "payload size is", "slot size is", "slot offset is", "total size in header is",
    "segment size is", "writer_pid is", "generation is", "period_ns is", "writer_state is"};

class Fuzzer {
 public:
  explicit Fuzzer(uint64_t seed) : rng_(seed) {}

  uint64_t u64() { return rng_(); }
  bool chance(unsigned percent) { return rng_() % 100 < percent; }
  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(rng_() % n); }

  // Values that break range checks and arithmetic.
  uint64_t adversarial() {
    static const uint64_t kValues[] = {0, 1, 2, 3, 0x7fffffffffffffffULL, 0x8000000000000000ULL, ~0ULL, ~0ULL - 1,
                                       0xffffffffULL, 0x100000000ULL, 4'194'304, 4'194'305, 9'999, 10'000,
                                       3'600'000'000'000ULL, 3'600'000'000'001ULL};
    return chance(70) ? kValues[below(std::size(kValues))] : u64();
  }

  // Mutates `image` (a valid object of `valid_size` bytes): header fields, random bytes, counters.
  void mutate(std::vector<unsigned char>& image, std::size_t header_size, const std::vector<std::size_t>& counters) {
    const unsigned rounds = static_cast<unsigned>(below(4));
    for (unsigned r = 0; r < rounds; ++r) {
      if (image.empty()) return;
      switch (below(4)) {
        case 0: {  // an 8-byte header word
          const std::size_t at = below(header_size / 8) * 8;
          const uint64_t v = adversarial();
          if (at + 8 <= image.size()) std::memcpy(image.data() + at, &v, 8);
          break;
        }
        case 1: {  // a 4-byte header word
          const std::size_t at = below(header_size / 4) * 4;
          const auto v = static_cast<uint32_t>(adversarial());
          if (at + 4 <= image.size()) std::memcpy(image.data() + at, &v, 4);
          break;
        }
        case 2:  // any byte anywhere
          image[below(image.size())] = static_cast<unsigned char>(u64());
          break;
        default:  // a seqlock counter: even mostly (an odd one costs a reader's whole bound)
          if (!counters.empty()) {
            const std::size_t at = counters[below(counters.size())];
            const uint64_t v = chance(5) ? (u64() | 1U) : (u64() & ~uint64_t{1});
            if (at + 8 <= image.size()) std::memcpy(image.data() + at, &v, 8);
          }
      }
    }
  }

  std::size_t size_for(std::size_t valid, std::size_t header) {
    switch (below(10)) {
      case 0: return 0;
      case 1: return below(header);
      case 2: return header;
      case 3: return valid - 1 - below(64);
      case 4: return valid + 1 + below(8192);
      default: return valid;
    }
  }

 private:
  std::mt19937_64 rng_;
};

// Replaces the object `name` with `image`, as its owner (this process): trusted, so the header
// checks are what is fuzzed.
void put_object(const std::string& name, const std::vector<unsigned char>& image) {
  ::shm_unlink(name.c_str());
  const int fd = ::shm_open(name.c_str(), O_RDWR | O_CREAT | O_EXCL, 0640);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::ftruncate(fd, static_cast<off_t>(image.size())), 0);
  if (!image.empty()) {
    ASSERT_EQ(::pwrite(fd, image.data(), image.size(), 0), static_cast<ssize_t>(image.size()));
  }
  ::close(fd);
}

// The bytes of a valid object, as its writer made it.
std::vector<unsigned char> snapshot(const std::string& name, std::size_t size) {
  std::vector<unsigned char> image(size);
  const int fd = ::shm_open(name.c_str(), O_RDONLY, 0);
  EXPECT_GE(fd, 0);
  EXPECT_EQ(::pread(fd, image.data(), size, 0), static_cast<ssize_t>(size));
  ::close(fd);
  return image;
}

bool names_a_field(const std::string& what, const std::string& name, const std::vector<std::string>& fields) {
  if (what.find(name) == std::string::npos) return false;
  for (const std::string& f : fields)
    if (what.find(f) != std::string::npos) return true;
  return false;
}

// Rewrites random payload words of the live object under the reader.
void scribble(const std::string& name, std::size_t header, std::size_t size, Fuzzer& f) {
  const int fd = ::shm_open(name.c_str(), O_RDWR, 0);
  ASSERT_GE(fd, 0);
  for (int i = 0; i < 8; ++i) {
    const std::size_t at = header + f.below((size - header) / 8) * 8;
    uint64_t v = f.adversarial();
    if (at % 64 == 0) v &= ~uint64_t{1};  // a Seqlock's counter: keep it even
    ASSERT_EQ(::pwrite(fd, &v, 8, static_cast<off_t>(at)), 8);
  }
  ::close(fd);
}

// Every read path of an accepted segment; nothing to check but that each returns.
void read_everything(const SegmentReader& r) {
  State s{};
  (void)r.read_state(s);
  Stats st{};
  (void)r.read_stats(st);
  for (uint32_t m = 0; m <= kMetricCount + 1; ++m) (void)r.read_histogram(static_cast<Metric>(m));
  (void)r.liveness(monotonic_ns());
  (void)r.check_writer();
  (void)r.generation_changed();
  RingCursor c = r.ring_cursor();
  RingCursor from1 = r.ring_cursor_from(1);
  RingSample rs{};
  for (int i = 0; i < 4; ++i) {
    (void)c.next(rs);
    (void)from1.next(rs);
  }
  (void)r.wait_for_new_sample(s.sample_seq, monotonic_ns() + 20'000, s);
  EXPECT_GE(r.period_ns(), kMinPeriodNs);
  EXPECT_LE(r.period_ns(), kMaxPeriodNs);
}

TEST(ShmFuzz, ReadersSurviveRandomAndAdversarialSegmentsAndChannels) {
  const ScopedName seg("fuzz");
  const ScopedName ch("fuzz.channel");
  char tmpl[] = "/tmp/cubed.fuzz.XXXXXX";
  const std::string locks = ::mkdtemp(tmpl);
  std::vector<unsigned char> valid_segment, valid_channel;
  {
    SegmentWriter w = SegmentWriter::create(seg.name, WriterInfo{}, locks);
    w.set_running();
    State s{};
    s.sample_seq = 1;
    s.publish_time_ns = monotonic_ns();
    w.publish(s);
    valid_segment = snapshot(seg.name, sizeof(Segment));
    auto cw = ChannelWriter<MotorReport>::create(ch.name, 5'000'000, locks);
    cw.publish(MotorReport{});
    valid_channel = snapshot(ch.name, sizeof(ChannelSegment<MotorReport>));
  }
  ::rmdir(locks.c_str());
  std::vector<std::size_t> seg_counters = {offsetof(Segment, state), offsetof(Segment, stats)};
  for (std::size_t i = 0; i < kRingCapacity; i += 97) seg_counters.push_back(offsetof(Segment, ring) + i * 128);
  const std::vector<std::size_t> ch_counters = {offsetof(ChannelSegment<MotorReport>, slot)};

  const uint64_t seed = std::random_device{}();
  Fuzzer f(seed);
  std::map<std::string, uint64_t> refusals;
  uint64_t cases = 0, accepted = 0;
  const int64_t until = monotonic_ns() + fuzz_budget_ns();
  while (monotonic_ns() < until) {
    ++cases;
    const bool channel = f.chance(30);
    const std::string& name = channel ? ch.name : seg.name;
    const std::size_t header = channel ? sizeof(ChannelHeader) : sizeof(Header);
    std::vector<unsigned char> image = channel ? valid_channel : valid_segment;
    if (f.chance(5)) {
      for (auto& b : image) b = static_cast<unsigned char>(f.u64());  // all random
    }
    image.resize(f.size_for(image.size(), header), 0);
    f.mutate(image, header, channel ? ch_counters : seg_counters);
    put_object(name, image);
    try {
      if (channel) {
        const auto r = ChannelReader<MotorReport>::open(name);
        MotorReport m{};
        (void)r.read(m, 20'000);
        (void)r.writer_state();
        (void)r.generation_changed();
        scribble(name, header, image.size(), f);
        (void)r.read(m, 20'000);
      } else {
        SegmentReader r = SegmentReader::open(name);
        read_everything(r);
        scribble(name, header, image.size(), f);
        read_everything(r);
      }
      ++accepted;
    } catch (const SegmentError& e) {
      const std::string what = e.what();
      ASSERT_TRUE(names_a_field(what, name, channel ? kChannelFields : kSegmentFields))
          << "a refusal that names no field (seed " << seed << ", case " << cases << "): " << what;
      // The field: the words before " is" (or the first word: "carries", "size").
      const std::string reason = what.substr(what.find("': ") + 3);
      const std::size_t is = reason.find(" is ");
      ++refusals[reason.substr(0, is < 30 ? is : reason.find(' '))];
    }
  }
  std::printf("%llu cases (seed %llu): %llu accepted, refusals by first words:\n",
              static_cast<unsigned long long>(cases), static_cast<unsigned long long>(seed),
              static_cast<unsigned long long>(accepted));
  for (const auto& [k, n] : refusals) std::printf("  %6llu  %s\n", static_cast<unsigned long long>(n), k.c_str());
  EXPECT_GT(cases, 200U) << "the fuzzer barely ran";
  EXPECT_GT(accepted, 0U) << "no case got past open(): the read paths went untested";
  EXPECT_GT(refusals.size(), 5U) << "too few kinds of refusal: the mutations are too tame";
}

}  // namespace
}  // namespace cubed::shm::test
