#pragma once
/// Host-side text for CanBus contract results (can_bus_contract.hpp): what the gtest runner and
/// wheelload-socketcan-check print. Host only (std::string, snprintf); the target runner prints
/// with hal::mcu::TextBuffer instead.
#include <cstdio>
#include <string>

#include "can_bus_contract.hpp"

namespace wheelload::contract {

/// A frame as candump shows it, flags first: "ERR RTR 18FEEA17 [8] 01 02 ... @1000us"; a CAN FD
/// frame with "FD " (and "BRS ") first and up to 64 bytes.
inline std::string describe_frame(const hal::CanFrame& f) {
  char buf[320];
  int n = std::snprintf(buf, sizeof buf, "%s%s%s%s%0*X [%u]", f.fd ? "FD " : "", f.brs ? "BRS " : "",
                        f.error ? "ERR " : "", f.remote ? "RTR " : "", f.extended || f.error ? 8 : 3,
                        static_cast<unsigned>(f.id), static_cast<unsigned>(f.dlc));
  if (!f.remote) {
    for (unsigned i = 0; i < f.dlc && i < hal::kCanFdMaxLength && n > 0 && n < 290; ++i) {
      n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n), " %02X", f.data[i]);
    }
  }
  if (n > 0 && n < 290) {
    std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n), " @%lluus",
                  static_cast<unsigned long long>(f.timestamp_us));
  }
  return buf;
}

/// One line: the message, the status that failed it (if any), and the frames sent and received.
inline std::string describe_result(const CheckResult& r) {
  std::string text = r.message;
  if (r.status != hal::CanStatus::kOk) text += std::string(" (status ") + status_name(r.status) + ")";
  if (r.have_frames) {
    text += ": sent " + describe_frame(r.expected) + ", got " +
            (r.got.dlc == 0 && r.got.id == 0 && r.got.timestamp_us == 0 && !r.got.error ? std::string("nothing")
                                                                                     : describe_frame(r.got));
  }
  return text;
}

}  // namespace wheelload::contract
