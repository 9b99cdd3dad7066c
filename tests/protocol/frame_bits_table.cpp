// Prints protocol/bus_load.hpp's frame bit counts for every frame format and payload length,
// one line each, for tests/protocol/can_frame_bits.py to check against frames it builds bit by bit:
//   <classic|fd> <std|ext> <bytes> <unstuffed nominal> <unstuffed data> <worst nominal> <worst data>
// (FD lines with BRS; the payload lengths FD can carry).
#include <cstdio>

#include "wheelload/protocol/bus_load.hpp"

namespace wp = wheelload::protocol;

int main() {
  const int fd_lengths[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  for (int fd = 0; fd <= 1; ++fd) {
    for (int ext = 0; ext <= 1; ++ext) {
      for (int bytes : fd_lengths) {
        if (!fd && bytes > 8) continue;
        const wp::FrameBits u = wp::frame_bits(ext != 0, fd != 0, fd != 0, bytes, false);
        const wp::FrameBits w = wp::frame_bits(ext != 0, fd != 0, fd != 0, bytes, true);
        std::printf("%s %s %d %d %d %d %d\n", fd ? "fd" : "classic", ext ? "ext" : "std", bytes, u.nominal_bits,
                    u.data_bits, w.nominal_bits, w.data_bits);
      }
    }
  }
  return 0;
}
