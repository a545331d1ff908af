// What the Fast DDS listener and publisher share: command line, participant and ROS default QoS.
//
// Discovery stays on this host: UDPv4 on 127.0.0.1 only (no shared memory, no multicast), SPDP
// sent to the well-known unicast ports of participant ids 0..9 on 127.0.0.1, which is where a
// Cyclone DDS participant with ParticipantIndex auto and Peer 127.0.0.1 listens.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

namespace boomstab_interop {

// --name value pairs; every option is required unless it has a default.
class Options {
 public:
  Options(int argc, char** argv, std::map<std::string, std::string> defaults)
      : values_(std::move(defaults)) {
    for (int i = 1; i + 1 < argc; i += 2) {
      std::string name = argv[i];
      if (name.rfind("--", 0) != 0) throw std::invalid_argument("expected --option, got " + name);
      values_[name.substr(2)] = argv[i + 1];
    }
  }
  std::string get(const std::string& name) const {
    auto found = values_.find(name);
    if (found == values_.end()) throw std::invalid_argument("missing option --" + name);
    return found->second;
  }
  double number(const std::string& name) const { return std::stod(get(name)); }

 private:
  std::map<std::string, std::string> values_;
};

inline void say(const std::string& line) {
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

// Prints topic, type name, USER_DATA and GUID of every remote writer and reader:
//   DISCOVERED WRITER topic=rt/x type=pkg::msg::dds_::T_ user_data=typehash=RIHS01_..; guid=..
// (ROS 2 Jazzy puts "typehash=RIHS01_<hex>;" in USER_DATA; the GUID is the endpoint's gid).
class DiscoveryPrinter : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERED_WRITER) return;
    if (info.info.guid().guidPrefix == participant->guid().guidPrefix) return;  // our own
    print("WRITER", info.info.topicName().to_string(), info.info.typeName().to_string(),
          info.info.m_qos.m_userData.data_vec(), info.info.guid());
  }

  void on_subscriber_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::ReaderDiscoveryInfo::DISCOVERED_READER) return;
    if (info.info.guid().guidPrefix == participant->guid().guidPrefix) return;  // our own
    print("READER", info.info.topicName().to_string(), info.info.typeName().to_string(),
          info.info.m_qos.m_userData.data_vec(), info.info.guid());
  }

 private:
  void print(const char* kind, const std::string& topic, const std::string& type,
             const std::vector<eprosima::fastrtps::rtps::octet>& user_data,
             const eprosima::fastrtps::rtps::GUID_t& guid) {
    say(std::string("DISCOVERED ") + kind + " topic=" + topic + " type=" + type + " user_data=" +
        std::string(user_data.begin(), user_data.end()) + " guid=" + hex(guid));
  }

  static std::string hex(const eprosima::fastrtps::rtps::GUID_t& guid) {
    std::string out;
    char byte[3];
    for (auto octet : guid.guidPrefix.value) {
      std::snprintf(byte, sizeof(byte), "%02x", octet);
      out += byte;
    }
    for (auto octet : guid.entityId.value) {
      std::snprintf(byte, sizeof(byte), "%02x", octet);
      out += byte;
    }
    return out;
  }
};

inline eprosima::fastdds::dds::DomainParticipant* create_participant(
    int domain_id, const std::string& name, DiscoveryPrinter* listener) {
  using eprosima::fastrtps::rtps::IPLocator;
  using eprosima::fastrtps::rtps::Locator_t;
  eprosima::fastdds::dds::DomainParticipantQos qos;
  qos.name(name);
  qos.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.emplace_back("127.0.0.1");
  // Cyclone DDS picks participant indices 0, 1, 2...: send SPDP to the ports of ids 0..9.
  udp->maxInitialPeersRange = 10;
  qos.transport().user_transports.push_back(udp);

  Locator_t loopback;  // port 0: Fast DDS fills in the well-known ports
  loopback.kind = LOCATOR_KIND_UDPv4;
  IPLocator::setIPv4(loopback, 127, 0, 0, 1);
  // A unicast metatraffic locator of our own replaces the default multicast one.
  qos.wire_protocol().builtin.metatrafficUnicastLocatorList.push_back(loopback);
  qos.wire_protocol().builtin.initialPeersList.push_back(loopback);
  qos.wire_protocol().builtin.avoid_builtin_multicast = true;
  qos.wire_protocol().builtin.discovery_config.initial_announcements.count = 10;
  qos.wire_protocol().builtin.discovery_config.initial_announcements.period = {0, 100000000};
  qos.wire_protocol().participant_id = -1;  // first free id
  auto* participant =
      eprosima::fastdds::dds::DomainParticipantFactory::get_instance()->create_participant(
          domain_id, qos, listener, eprosima::fastdds::dds::StatusMask::none());
  if (participant == nullptr) throw std::runtime_error("create_participant failed");
  return participant;
}

inline std::vector<eprosima::fastrtps::rtps::octet> as_octets(const std::string& text) {
  return {text.begin(), text.end()};
}

// ROS 2 default QoS (rmw_qos_profile_default): reliable, volatile, keep last 10.
// durability "transient_local" with depth 1 is what rmw uses for ros_discovery_info.
template <typename EndpointQos>
void ros_default_qos(EndpointQos& qos, const std::string& type_hash,
                     const std::string& durability = "volatile") {
  qos.reliability().kind = eprosima::fastdds::dds::RELIABLE_RELIABILITY_QOS;
  qos.history().kind = eprosima::fastdds::dds::KEEP_LAST_HISTORY_QOS;
  if (durability == "transient_local") {
    qos.durability().kind = eprosima::fastdds::dds::TRANSIENT_LOCAL_DURABILITY_QOS;
    qos.history().depth = 1;
  } else if (durability == "volatile") {
    qos.durability().kind = eprosima::fastdds::dds::VOLATILE_DURABILITY_QOS;
    qos.history().depth = 10;
  } else {
    throw std::invalid_argument("--durability: volatile or transient_local, not " + durability);
  }
  // as rmw_fastrtps: payloads of unbounded types grow as needed
  qos.endpoint().history_memory_policy =
      eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  qos.data_sharing().off();
  if (!type_hash.empty()) {
    qos.user_data().data_vec(as_octets("typehash=" + type_hash + ";"));
  }
}

}  // namespace boomstab_interop
