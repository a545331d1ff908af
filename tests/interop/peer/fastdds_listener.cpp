// Fast DDS 2.x listener for one ROS 2 topic, registered as rmw_fastrtps would register it.
//
//   fastdds_listener --domain 42 --topic rt/boom/x --type sensor_msgs::msg::dds_::FluidPressure_
//                    --leaves i32,u32,str,f64,f64 --count 5 [--timeout 20] [--typehash RIHS01_..]
//                    [--durability volatile|transient_local]
// (--leaves raw: take samples of any type undecoded; the SAMPLE line then has [] as values.)
//
// Prints "READY" once its reader exists, "MATCHED <n>" when writers match, "DISCOVERED ..." for
// remote endpoints on the topic (with their USER_DATA), then one line per sample:
//   SAMPLE <json array of the leaf values> <hex of the CDR payload>
// and exits 0 after --count samples (once the writers have gone, or 1 s later), 3 on timeout.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include "peer_common.hpp"
#include "ros_cdr_type.hpp"

namespace fdds = eprosima::fastdds::dds;
using boomstab_interop::say;

class SampleListener : public fdds::DataReaderListener {
 public:
  explicit SampleListener(boomstab_interop::RosCdrType* type) : type_(type) {}

  void on_subscription_matched(fdds::DataReader*,
                               const fdds::SubscriptionMatchedStatus& status) override {
    matched = status.current_count;
    say("MATCHED " + std::to_string(status.current_count));
  }

  void on_data_available(fdds::DataReader* reader) override {
    boomstab_interop::Sample sample;
    fdds::SampleInfo info;
    std::lock_guard<std::mutex> lock(mutex_);
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      say("SAMPLE " + type_->to_json(sample) + " " + type_->last_payload_hex());
      ++received;
    }
  }

  std::atomic<int> received{0};
  std::atomic<int> matched{0};

 private:
  boomstab_interop::RosCdrType* type_;
  std::mutex mutex_;
};

int main(int argc, char** argv) {
  try {
    boomstab_interop::Options options(argc, argv, {{"timeout", "20"}, {"typehash", ""}, {"durability", "volatile"}});
    const std::string topic_name = options.get("topic");
    const int count = static_cast<int>(options.number("count"));
    auto* type = new boomstab_interop::RosCdrType(
        options.get("type"), boomstab_interop::parse_leaves(options.get("leaves")));
    fdds::TypeSupport type_support(type);

    boomstab_interop::DiscoveryPrinter discovery;
    auto* participant = boomstab_interop::create_participant(
        static_cast<int>(options.number("domain")), "boomstab_fastdds_listener", &discovery);
    type_support.register_type(participant);
    auto* topic = participant->create_topic(topic_name, type_support.get_type_name(),
                                            fdds::TOPIC_QOS_DEFAULT);
    auto* subscriber = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    fdds::DataReaderQos reader_qos = subscriber->get_default_datareader_qos();
    boomstab_interop::ros_default_qos(reader_qos, options.get("typehash"),
                                      options.get("durability"));
    SampleListener listener(type);
    auto* reader = subscriber->create_datareader(topic, reader_qos, &listener);
    if (topic == nullptr || reader == nullptr) throw std::runtime_error("create_datareader failed");
    say("READY");

    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::milliseconds(static_cast<int64_t>(
                              1000 * options.number("timeout")));
    while (listener.received < count && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    // Stay until the writers have gone (at most 1 s more), so that they get our
    // acknowledgements: a reader that leaves first keeps a reliable writer waiting for the
    // lease to expire. (Fast DDS answers a heartbeat within milliseconds; a Cyclone writer's
    // leave is not always seen before its lease ends, hence the bound.)
    const auto linger_until = std::min<std::chrono::steady_clock::time_point>(
        deadline, std::chrono::steady_clock::now() + std::chrono::seconds(1));
    while (listener.matched > 0 && std::chrono::steady_clock::now() < linger_until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    const int received = listener.received;
    subscriber->delete_datareader(reader);
    participant->delete_subscriber(subscriber);
    participant->delete_topic(topic);
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
    say("DONE " + std::to_string(received));
    return received >= count ? 0 : 3;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "fastdds_listener: %s\n", error.what());
    return 2;
  }
}
