#pragma once
// A motor-report channel whose writer "died" between its two counter stores, after its first
// message (seq 1): the slot's counter odd, the payload whatever it was. The writer object
// still lives, so it can resume.
#include <cstddef>
#include <cstdint>
#include <string>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/motor_messages.hpp>

#include "raw_mapping.hpp"
#include "test_names.hpp"

namespace cubed::shm::test {

struct StuckChannel {
  explicit StuckChannel(const std::string& what, const std::string& lock_dir = {})
      : ch(what),
        writer(ChannelWriter<MotorReport>::create(ch.name, 5'000'000, lock_dir)),
        reader(ChannelReader<MotorReport>::open(ch.name)),
        raw(ch.name, sizeof(ChannelSegment<MotorReport>)) {
    MotorReport m{};
    m.seq = 1;
    writer.publish(m);
    const std::size_t at = offsetof(ChannelSegment<MotorReport>, slot);  // a Seqlock's counter is its first word
    if (raw.mem) raw.poke<uint64_t>(at, raw.peek<uint64_t>(at) + 1);
  }
  ScopedName ch;
  ChannelWriter<MotorReport> writer;
  ChannelReader<MotorReport> reader;
  RawMapping raw;
};

}  // namespace cubed::shm::test
