#include "wheelload/harness/record_bus.hpp"

#include <charconv>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string_view>

#include <fmt/format.h>

#include "wheelload/common/text.hpp"

namespace wheelload::harness {

hal::CanStatus RecordingCanBus::send(const hal::CanFrame& frame) {
  const hal::CanStatus st = inner_.send(frame);
  if (st != hal::CanStatus::kOk) {
    ++counters_.not_sent;
    return st;
  }
  hal::CanFrame copy = frame;
  copy.timestamp_us = epoch_us_ + now_us_;
  if (sink_.send(copy) == hal::CanStatus::kOk) ++counters_.frames_recorded;
  else ++counters_.sink_failures;
  return st;
}

}  // namespace wheelload::harness
