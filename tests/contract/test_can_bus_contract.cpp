// The hal::CanBus contract (can_bus_contract.hpp) on the host backends, one gtest case per check:
//   MemoryCanBus  node 0 sends, node 1 receives (loopback off);
//   candump       CandumpLogWriter writes the frames, a ReplayCanBus over what it wrote reads them
//                 back: the replay backend's loopback.
// A check the backend cannot run (a capability it lacks) is reported as skipped, with the reason.
#include <gtest/gtest.h>

#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "can_bus_contract.hpp"
#include "contract_report.hpp"
#include "wheelload/hal/candump_log/candump_log_reader.hpp"
#include "wheelload/hal/candump_log/candump_log_writer.hpp"
#include "wheelload/hal/candump_log/replay_can_bus.hpp"
#include "wheelload/hal/memory/memory_can_bus.hpp"

namespace hal = wheelload::hal;
namespace contract = wheelload::contract;
namespace cl = wheelload::hal::candump_log;
using wheelload::hal::memory::MemoryCanBus;

namespace {

class MemoryFixture final : public contract::CanBusFixture {
 public:
  static constexpr std::size_t kDepth = 64;

  MemoryFixture() {
    caps_.max_batch = kDepth;
    caps_.sends_error_frames = {true, ""};  // the hub delivers what a node sends, error frames too
    caps_.fd_frames = {true, ""};           // the hub is a CAN FD bus
    caps_.why_never_full =
        "MemoryCanBus::send() never returns kFull (documented: a full receive queue drops the frame "
        "and counts it, as an RX FIFO overrun would)";
    reset();
  }
  void reset() override {
    hub_ = std::make_unique<MemoryCanBus>(2, kDepth);
    hub_->set_time_us(1000000);
  }
  hal::CanBus& sender() override { return hub_->node(0); }
  hal::CanBus& receiver() override { return hub_->node(1); }
  void deliver() override { hub_->set_time_us(hub_->time_us() + 100); }
  std::uint64_t now_us() override { return hub_->time_us(); }
  const contract::CanBusCapabilities& capabilities() const override { return caps_; }

 private:
  contract::CanBusCapabilities caps_;
  std::unique_ptr<MemoryCanBus> hub_;
};

class CandumpFixture final : public contract::CanBusFixture {
 public:
  CandumpFixture() {
    caps_.max_batch = 64;
    // Each deliver() replays the log written since the last one; at its end the replay is closed.
    caps_.idle_status = hal::CanStatus::kClosed;
    caps_.sends_error_frames = {true, ""};  // written with CAN_ERR_FLAG, read back as error frames
    caps_.fd_frames = {true, ""};           // written as `##` lines, read back as FD frames
    caps_.restamps_sent_frames = {
        false,
        "CandumpLogWriter writes a non-zero frame.timestamp_us as the log time (documented: a "
        "replay's output keeps the log's times)"};
    caps_.why_never_full = "a log writer is never full";
    reset();
  }
  void reset() override {
    now_us_ = 1600000000000000u;  // log time: microseconds since the Unix epoch
    // The writer and the replay refer to the streams: they go first.
    writer_.reset();
    replay_.reset();
    reader_.reset();
    log_ = std::make_unique<std::ostringstream>();
    writer_ = std::make_unique<cl::CandumpLogWriter>(*log_, "vcan0");
    writer_->set_time_us(now_us_);
    consumed_ = 0;
    replay_from_here();
  }
  hal::CanBus& sender() override { return *writer_; }
  hal::CanBus& receiver() override { return *replay_; }
  void deliver() override {
    now_us_ += 100;
    writer_->set_time_us(now_us_);
    replay_from_here();
  }
  std::uint64_t now_us() override { return now_us_; }
  const contract::CanBusCapabilities& capabilities() const override { return caps_; }

 private:
  // A replay of what the writer wrote since the last call, at the current log time.
  void replay_from_here() {
    const std::string text = log_->str();
    replay_.reset();
    reader_.reset();
    in_ = std::make_unique<std::istringstream>(text.substr(consumed_));
    consumed_ = text.size();
    cl::CandumpReaderOptions options;
    options.strict = true;  // the writer's output must read back without a single bad line
    reader_ = std::make_unique<cl::CandumpLogReader>(*in_, "contract.log", options);
    replay_ = std::make_unique<cl::ReplayCanBus>(*reader_);
    replay_->set_time_us(now_us_);
  }

  contract::CanBusCapabilities caps_;
  std::uint64_t now_us_ = 0;
  std::unique_ptr<std::ostringstream> log_;
  std::unique_ptr<cl::CandumpLogWriter> writer_;
  std::size_t consumed_ = 0;
  std::unique_ptr<std::istringstream> in_;
  std::unique_ptr<cl::CandumpLogReader> reader_;
  std::unique_ptr<cl::ReplayCanBus> replay_;
};

template <class Fixture>
void run_contract_check(std::size_t index) {
  Fixture fixture;
  const contract::ContractCheck& check = contract::kCanBusContract[index];
  const contract::CheckResult r = contract::run_check(check, fixture);
  if (r.outcome == contract::Outcome::kSkip) GTEST_SKIP() << check.name << ": " << r.message;
  EXPECT_EQ(r.outcome, contract::Outcome::kPass)
      << check.name << " (" << check.what << "): " << contract::describe_result(r);
}

std::string check_name(const testing::TestParamInfo<std::size_t>& info) {
  return contract::kCanBusContract[info.param].name;
}

class MemoryCanBusContract : public testing::TestWithParam<std::size_t> {};
class CandumpCanBusContract : public testing::TestWithParam<std::size_t> {};

}  // namespace

TEST_P(MemoryCanBusContract, Holds) { run_contract_check<MemoryFixture>(GetParam()); }
TEST_P(CandumpCanBusContract, Holds) { run_contract_check<CandumpFixture>(GetParam()); }

INSTANTIATE_TEST_SUITE_P(Check, MemoryCanBusContract, testing::Range<std::size_t>(0, contract::kCanBusContractSize),
                         check_name);
INSTANTIATE_TEST_SUITE_P(Check, CandumpCanBusContract, testing::Range<std::size_t>(0, contract::kCanBusContractSize),
                         check_name);

// The contract can fail: a backend that changes a data byte, or accepts what it must refuse, is
// caught (a check that cannot fail checks nothing).
namespace {

class CorruptingBus final : public hal::CanBus {
 public:
  explicit CorruptingBus(hal::CanBus& inner) : inner_(inner) {}
  hal::CanStatus send(const hal::CanFrame& frame) override {
    hal::CanFrame f = frame;
    if (f.dlc > 8) return hal::CanStatus::kOk;  // swallows what it should refuse
    if (f.dlc >= 8 && !f.remote) f.data[7] = static_cast<std::uint8_t>(f.data[7] ^ 0x01);
    return inner_.send(f);
  }
  hal::CanStatus receive(hal::CanFrame& out) override { return inner_.receive(out); }

 private:
  hal::CanBus& inner_;
};

class CorruptingFixture final : public contract::CanBusFixture {
 public:
  void reset() override {
    inner_.reset();
    bus_ = std::make_unique<CorruptingBus>(inner_.sender());
  }
  hal::CanBus& sender() override { return *bus_; }
  hal::CanBus& receiver() override { return inner_.receiver(); }
  void deliver() override { inner_.deliver(); }
  std::uint64_t now_us() override { return inner_.now_us(); }
  const contract::CanBusCapabilities& capabilities() const override { return inner_.capabilities(); }

 private:
  MemoryFixture inner_;
  std::unique_ptr<CorruptingBus> bus_;
};

contract::CheckResult run_named(contract::CanBusFixture& fixture, const std::string& name) {
  for (const contract::ContractCheck& c : contract::kCanBusContract) {
    if (name == c.name) return contract::run_check(c, fixture);
  }
  ADD_FAILURE() << "no check named " << name;
  return {};
}

}  // namespace

TEST(CanBusContract, CatchesABackendThatChangesDataOrAcceptsInvalidFrames) {
  CorruptingFixture fixture;
  const contract::CheckResult data = run_named(fixture, "data_bytes_kept");
  EXPECT_EQ(data.outcome, contract::Outcome::kFail);
  EXPECT_STREQ(data.message, "a data byte came back changed");
  EXPECT_EQ(contract::describe_result(data),
            "a data byte came back changed: sent 100 [8] 00 01 02 03 04 05 06 07 @0us, got 100 [8] 00 01 02 "
            "03 04 05 06 06 @1000000us");
  const contract::CheckResult dlc = run_named(fixture, "invalid_dlc_refused");
  EXPECT_EQ(dlc.outcome, contract::Outcome::kFail);
  EXPECT_EQ(dlc.status, hal::CanStatus::kOk);
  EXPECT_STREQ(dlc.message, "send() did not refuse dlc 9 with kError");
}

TEST(CanBusContract, EveryCheckHasAUniqueIdentifierName) {
  for (std::size_t i = 0; i < contract::kCanBusContractSize; ++i) {
    const std::string name = contract::kCanBusContract[i].name;
    EXPECT_EQ(name.find_first_not_of("abcdefghijklmnopqrstuvwxyz_0123456789"), std::string::npos) << name;
    EXPECT_NE(std::string(contract::kCanBusContract[i].what), "");
    for (std::size_t j = 0; j < i; ++j) EXPECT_NE(name, contract::kCanBusContract[j].name);
  }
}

namespace {

// Hands out what the memory bus delivered in reverse order, per deliver().
class ReversingFixture final : public contract::CanBusFixture {
 public:
  class Receiver final : public hal::CanBus {
   public:
    hal::CanStatus send(const hal::CanFrame&) override { return hal::CanStatus::kError; }
    hal::CanStatus receive(hal::CanFrame& out) override {
      if (frames.empty()) return hal::CanStatus::kEmpty;
      out = frames.back();
      frames.pop_back();
      return hal::CanStatus::kOk;
    }
    std::vector<hal::CanFrame> frames;
  };

  explicit ReversingFixture(bool order_across_ids) : caps_(inner_.capabilities()) {
    caps_.order_across_ids = {order_across_ids, "reverses"};
  }
  void reset() override {
    inner_.reset();
    rx_.frames.clear();
  }
  hal::CanBus& sender() override { return inner_.sender(); }
  hal::CanBus& receiver() override { return rx_; }
  void deliver() override {
    inner_.deliver();
    hal::CanFrame f;
    // receive() pops from the back: the frame sent last comes out first.
    while (inner_.receiver().receive(f) == hal::CanStatus::kOk) rx_.frames.push_back(f);
  }
  std::uint64_t now_us() override { return inner_.now_us(); }
  const contract::CanBusCapabilities& capabilities() const override { return caps_; }

 private:
  MemoryFixture inner_;
  contract::CanBusCapabilities caps_;
  Receiver rx_;
};

}  // namespace

TEST(CanBusContract, CatchesReorderingAndAcceptsItAcrossIdsOnlyWhereDeclared) {
  ReversingFixture strict(true);
  EXPECT_EQ(run_named(strict, "standard_ids").outcome, contract::Outcome::kFail);
  EXPECT_STREQ(run_named(strict, "same_id_in_order").message, "frames of one id did not arrive in send order");
  ReversingFixture arbitrated(false);
  EXPECT_EQ(run_named(arbitrated, "standard_ids").outcome, contract::Outcome::kPass);
  EXPECT_EQ(run_named(arbitrated, "order_across_ids").outcome, contract::Outcome::kSkip);
  EXPECT_STREQ(run_named(arbitrated, "same_id_in_order").message, "frames of one id did not arrive in send order");
}
