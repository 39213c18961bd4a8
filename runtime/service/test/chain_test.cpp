// ServiceNode's chaining (service_node.hpp, "Chaining"), on real participants (the domain of
// $PENDANT_DOMAIN):
// - a chained call runs the next node's process_pending() on the caller's thread, right after the
//   caller's write, and finds the sample there: both vendors deliver to a reader of the same
//   process inside the write call (Cyclone DDS and Fast DDS, each on its own);
// - a node fed by a chain leaves its inputs off its wait set (its own wait does not wake for them);
// - process_pending() never runs on two threads at once, and no request is left unserved: every
//   run_pending() call made from two threads at once is followed by a process_pending() that starts
//   after it;
// - a chain's head whose input comes from another participant runs (and runs its chained node)
//   from the vendor's delivery of each sample, with no loop of its own running;
// - a stopped node takes no more calls from other threads.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "pendant/msg/all.hpp"
#include "pendant/service/service_node.hpp"

namespace ps = pendant::service;
namespace pd = pendant::dds;
namespace msg = pendant::msg;

namespace {

std::filesystem::path write_config() {
  const auto path = std::filesystem::temp_directory_path() / "pendant_chain_test.yaml";
  std::ofstream(path) << "services:\n  upstream: {}\n  downstream: {}\n  counter: {}\n";
  return path;
}

ps::ServiceOptions options(const std::string& name, pd::Vendor vendor = pd::Vendor::kCycloneDds) {
  ps::ServiceOptions o;
  o.service = name;
  o.instance = name;
  o.config_path = write_config();
  o.dds = pd::ParticipantOptions::from_env(name);
  o.dds.vendor = vendor;
  return o;
}

// Writes one ArmCommand (request_id = its count) each time it runs with something to send.
class Upstream final : public ps::ServiceNode {
 public:
  using ServiceNode::ServiceNode;
  void spin_once(pd::WaitSet& waitset) override { waitset.wait(std::chrono::milliseconds(1)); }
  void process_pending() override {
    if (!send_) return;
    send_ = false;
    msg::ArmCommand a{};
    a.request_id = ++sent_;
    writer_.write(a);
  }
  void send_one() { send_ = true; }
  std::uint64_t sent() const { return sent_; }

 protected:
  void configure_node(const pendant::config::ConfigNode&) override {
    writer_ = participant().create_writer<msg::ArmCommand>("state");
  }

 private:
  pd::Writer<msg::ArmCommand> writer_;
  bool send_ = false;
  std::uint64_t sent_ = 0;
};

// Takes every ArmCommand, noting the last request and the thread that took it.
class Downstream final : public ps::ServiceNode {
 public:
  using ServiceNode::ServiceNode;
  void spin_once(pd::WaitSet& waitset) override {
    woke_with_data_ = waitset.wait(std::chrono::milliseconds(200)) == pd::WaitResult::kData;
  }
  void process_pending() override {
    msg::ArmCommand a;
    while (reader_.take(a)) {
      last_request_.store(a.request_id);
      taken_on_.store(std::this_thread::get_id());
    }
  }
  std::uint64_t last_request() const { return last_request_.load(); }
  std::thread::id taken_on() const { return taken_on_.load(); }
  bool woke_with_data() const { return woke_with_data_; }
  bool matched() { return reader_.status().matched_writers > 0; }

 protected:
  void configure_node(const pendant::config::ConfigNode&) override {
    reader_ = participant().create_reader<msg::ArmCommand>("state");
    if (chain_head()) {
      run_on_delivery(reader_);
    } else if (!fed_by_chain()) {
      waitset().attach(reader_);
    }
  }

 private:
  pd::Reader<msg::ArmCommand> reader_;
  std::atomic<std::uint64_t> last_request_{0};  // the vendor's thread may write them (HeadRuns...)
  std::atomic<std::thread::id> taken_on_;
  bool woke_with_data_ = false;
};

// Counts its runs and catches two threads inside process_pending() at once.
class Counter final : public ps::ServiceNode {
 public:
  using ServiceNode::ServiceNode;
  void spin_once(pd::WaitSet&) override {}
  void process_pending() override {
    if (inside_.fetch_add(1) != 0) overlaps_.fetch_add(1);
    served_.store(requested.load());  // every request made before this point is served by this run
    std::this_thread::yield();        // widen the window for another thread to arrive
    runs_.fetch_add(1);
    inside_.fetch_sub(1);
  }
  std::atomic<std::uint64_t> requested{0};
  std::uint64_t served() const { return served_.load(); }
  std::uint64_t overlaps() const { return overlaps_.load(); }
  std::uint64_t runs() const { return runs_.load(); }

 protected:
  void configure_node(const pendant::config::ConfigNode&) override {}

 private:
  std::atomic<int> inside_{0};
  std::atomic<std::uint64_t> served_{0}, overlaps_{0}, runs_{0};
};

bool wait_until(const std::function<bool()>& done) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!done()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

}  // namespace

class ChainOnVendor : public ::testing::TestWithParam<pd::Vendor> {};

TEST_P(ChainOnVendor, DownstreamRunsOnTheWritersThreadRightAfterTheWrite) {
  Upstream up(options("upstream", GetParam()));
  Downstream down(options("downstream", GetParam()));
  up.chain_to(&down);  // before configuring: down leaves its reader off its wait set
  ASSERT_TRUE(down.fed_by_chain());
  up.configure();
  down.configure();
  ASSERT_TRUE(wait_until([&] { return down.matched(); }));
  up.start_taking_chained_calls();
  down.start_taking_chained_calls();
  for (int i = 0; i < 50; ++i) {
    up.send_one();
    up.run_pending();
    // Returned: the downstream node has already taken this very sample, on this thread.
    EXPECT_EQ(down.last_request(), up.sent()) << "sample " << i;
    EXPECT_EQ(down.taken_on(), std::this_thread::get_id()) << "sample " << i;
  }
  up.send_one();
  up.run_pending();
  down.spin_once(down.waitset());  // not attached: the wait times out, no data
  EXPECT_FALSE(down.woke_with_data());
  up.stop_taking_chained_calls();
  down.stop_taking_chained_calls();
}

TEST_P(ChainOnVendor, HeadRunsFromTheVendorsDelivery) {
  Downstream head(options("downstream", GetParam()));
  Counter next(options("counter", GetParam()));
  head.chain_to(&next);
  ASSERT_TRUE(head.chain_head());
  head.configure();
  next.configure();
  pd::Participant outside(options("upstream", GetParam()).dds);
  auto writer = outside.create_writer<msg::ArmCommand>("state");
  ASSERT_TRUE(wait_until([&] { return head.matched(); }));
  head.start_taking_chained_calls();
  next.start_taking_chained_calls();
  for (std::uint64_t i = 1; i <= 20; ++i) {
    msg::ArmCommand a{};
    a.request_id = i;
    ASSERT_TRUE(writer.write(a));
    // Nobody calls head.spin_once() or run_pending(): only the vendor's delivery can take it.
    EXPECT_TRUE(wait_until([&] { return head.last_request() == i; })) << "sample " << i;
    EXPECT_TRUE(wait_until([&] { return next.runs() >= i; })) << "sample " << i;
  }
  head.stop_taking_chained_calls();
  next.stop_taking_chained_calls();
}

INSTANTIATE_TEST_SUITE_P(Vendors, ChainOnVendor,
                         ::testing::Values(pd::Vendor::kCycloneDds, pd::Vendor::kFastDds),
                         [](const auto& p) { return std::string(pd::to_string(p.param)); });

TEST(Chain, ProcessPendingNeverOverlapsAndServesEveryRequest) {
  Counter counter(options("counter"));
  counter.configure();
  counter.start_taking_chained_calls();
  constexpr int kCalls = 20000;
  auto caller = [&] {
    for (int i = 0; i < kCalls; ++i) {
      counter.requested.fetch_add(1);
      counter.run_pending();
    }
  };
  std::thread a(caller), b(caller);
  a.join();
  b.join();
  EXPECT_EQ(counter.overlaps(), 0u);
  EXPECT_EQ(counter.served(), 2u * kCalls);  // the last request too
  EXPECT_GE(counter.runs(), 1u);
  EXPECT_LE(counter.runs(), 2u * kCalls);
  counter.stop_taking_chained_calls();
  const auto runs = counter.runs();
  std::thread late([&] { counter.run_pending(); });  // stopped: ignored
  late.join();
  EXPECT_EQ(counter.runs(), runs);
}
