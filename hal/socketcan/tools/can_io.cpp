// wheelload-can-io: moves frames between a SocketCAN interface and candump logs through the
// project's own backends (SocketCanBus, CandumpLogReader / CandumpLogWriter), so that VM tests
// can check them against can-utils (cansend, candump -L) with real tools and real files.
//
//   wheelload-can-io recv IFNAME COUNT OUT.log [TIMEOUT_S]  receive COUNT frames with SocketCanBus
//                                                          and write them with CandumpLogWriter
//   wheelload-can-io send IFNAME IN.log                    read IN.log with CandumpLogReader and
//                                                          send every frame with SocketCanBus
//   wheelload-can-io cat IN.log                            read IN.log and print each frame as
//                                                          the writer writes it, time 0 and
//                                                          interface "-": a canonical form to
//                                                          compare logs by
// Exit status: 0 done, 1 a frame was not sent / not received in time, 2 usage, 3 bad log line,
// 4 cannot open a file or the interface.
#include <poll.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include "wheelload/hal/candump_log/candump_log_reader.hpp"
#include "wheelload/hal/candump_log/candump_log_writer.hpp"
#include "wheelload/hal/socketcan/monotonic_clock.hpp"
#include "wheelload/hal/socketcan/socketcan_bus.hpp"

namespace hal = wheelload::hal;
namespace cl = wheelload::hal::candump_log;
namespace sc = wheelload::hal::socketcan;

namespace {

int usage() {
  std::fprintf(stderr,
               "usage: wheelload-can-io recv IFNAME COUNT OUT.log [TIMEOUT_S]\n"
               "       wheelload-can-io send IFNAME IN.log\n"
               "       wheelload-can-io cat IN.log\n");
  return 2;
}

bool parse_count(const std::string& text, long lo, long hi, long& out) {
  if (text.empty() || text.size() > 9 || text.find_first_not_of("0123456789") != std::string::npos) return false;
  out = std::strtol(text.c_str(), nullptr, 10);
  return out >= lo && out <= hi;
}

// Reads every frame of `path`; calls `each` for each. Returns 0, or 3 at the first malformed line
// (strict: a test log must be clean), 4 when the file cannot be read.
template <class F>
int for_each_frame(const std::string& path, F each) {
  cl::CandumpReaderOptions options;
  options.strict = true;
  std::unique_ptr<cl::CandumpLogReader> reader;
  try {
    reader = std::make_unique<cl::CandumpLogReader>(path, options);
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "wheelload-can-io: %s\n", e.what());
    return 4;
  }
  cl::CandumpRecord rec;
  for (;;) {
    switch (reader->next(rec)) {
      case cl::CandumpLogReader::Next::kFrame:
        if (int rc = each(rec); rc != 0) return rc;
        break;
      case cl::CandumpLogReader::Next::kMalformed:
        std::fprintf(stderr, "wheelload-can-io: %s\n", reader->last_error().message.c_str());
        return 3;
      case cl::CandumpLogReader::Next::kEnd:
        if (reader->read_failed()) {
          std::fprintf(stderr, "wheelload-can-io: cannot read '%s'\n", path.c_str());
          return 4;
        }
        return 0;
    }
  }
}

int recv_frames(const std::string& ifname, long count, const std::string& out_path, long timeout_s) {
  sc::SocketCanOptions options;
  options.timestamps = sc::SocketCanTimestamps::kRealtime;  // candump's clock
  options.error_frames = false;
  sc::SocketCanBus bus(ifname, options);
  cl::CandumpLogWriter writer(out_path, ifname, cl::CandumpFileMode::kAtomic);
  // Ready: the socket is bound, frames sent from now on arrive (the test waits for this line).
  std::printf("listening on %s (fd %s)\n", ifname.c_str(), bus.fd_capable() ? "on" : "off");
  std::fflush(stdout);
  const std::uint64_t end_us = sc::monotonic_now_us() + static_cast<std::uint64_t>(timeout_s) * 1000000u;
  long got = 0;
  while (got < count) {
    hal::CanFrame f;
    const hal::CanStatus s = bus.receive(f);
    if (s == hal::CanStatus::kOk) {
      if (writer.send(f) != hal::CanStatus::kOk) {
        std::fprintf(stderr, "wheelload-can-io: cannot write frame %ld to '%s'\n", got + 1, out_path.c_str());
        return 4;
      }
      ++got;
      continue;
    }
    if (s != hal::CanStatus::kEmpty) {
      std::fprintf(stderr, "wheelload-can-io: receive on %s failed (errno %d)\n", ifname.c_str(),
                   bus.counters().last_errno);
      return 1;
    }
    if (sc::monotonic_now_us() > end_us) {
      std::fprintf(stderr, "wheelload-can-io: %ld of %ld frames received on %s within %ld s\n", got, count,
                   ifname.c_str(), timeout_s);
      return 1;
    }
    pollfd p{bus.native_handle(), POLLIN, 0};
    ::poll(&p, 1, 100);
  }
  if (!writer.close()) {
    std::fprintf(stderr, "wheelload-can-io: %s\n", writer.last_error().c_str());
    return 4;
  }
  std::printf("received %ld frames (%llu CAN FD) on %s into %s\n", got,
              static_cast<unsigned long long>(bus.counters().fd_frames_received), ifname.c_str(), out_path.c_str());
  return 0;
}

int send_frames(const std::string& ifname, const std::string& in_path) {
  sc::SocketCanBus bus(ifname);
  long sent = 0;
  const int rc = for_each_frame(in_path, [&](const cl::CandumpRecord& rec) {
    hal::CanFrame f = rec.frame;
    f.timestamp_us = 0;
    for (int tries = 0;; ++tries) {
      const hal::CanStatus s = bus.send(f);
      if (s == hal::CanStatus::kOk) break;
      if (s != hal::CanStatus::kFull || tries > 1000) {
        std::fprintf(stderr, "wheelload-can-io: frame %ld of '%s' not sent on %s (status %d, errno %d)\n", sent + 1,
                     in_path.c_str(), ifname.c_str(), static_cast<int>(s), bus.counters().last_errno);
        return 1;
      }
      pollfd p{bus.native_handle(), POLLOUT, 0};
      ::poll(&p, 1, 10);
    }
    ++sent;
    return 0;
  });
  if (rc == 0) {
    std::printf("sent %ld frames (%llu CAN FD) on %s\n", sent,
                static_cast<unsigned long long>(bus.counters().fd_frames_sent), ifname.c_str());
  }
  return rc;
}

int cat_frames(const std::string& in_path) {
  return for_each_frame(in_path, [](const cl::CandumpRecord& rec) {
    const std::string line = cl::candump_line(rec.frame, "-", 0);
    std::fputs(line.c_str(), stdout);
    return 0;
  });
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  try {
    if (mode == "recv" && (argc == 5 || argc == 6)) {
      long count = 0, timeout_s = 30;
      if (!parse_count(argv[3], 1, 1000000, count)) {
        std::fprintf(stderr, "wheelload-can-io: COUNT '%s' must be a whole number 1..1000000\n", argv[3]);
        return 2;
      }
      if (argc == 6 && !parse_count(argv[5], 1, 3600, timeout_s)) {
        std::fprintf(stderr, "wheelload-can-io: TIMEOUT_S '%s' must be a whole number 1..3600\n", argv[5]);
        return 2;
      }
      return recv_frames(argv[2], count, argv[4], timeout_s);
    }
    if (mode == "send" && argc == 4) return send_frames(argv[2], argv[3]);
    if (mode == "cat" && argc == 3) return cat_frames(argv[2]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "wheelload-can-io: %s\n", e.what());
    return 4;
  }
  return usage();
}
