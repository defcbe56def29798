// A ROS 2 node on Eclipse Cyclone DDS without rclcpp: the participant and its discovery
// settings, each topic and QoS as ROS 2 puts them on DDS, and the node's entry in
// `ros_discovery_info` that makes it a node to `ros2 node list`. What each convention is and
// where ROS 2 defines it:
// - domain: ROS_DOMAIN_ID (ros2/rcl rcl/src/rcl/domain_id.c; 0-232, the RTPS port mapping's
//   limit with the default ports), Humble's ROS_LOCALHOST_ONLY and Jazzy's
//   ROS_AUTOMATIC_DISCOVERY_RANGE / ROS_STATIC_PEERS (rcl/src/rcl/discovery_options.c), turned
//   into a Cyclone configuration and followed by CYCLONEDDS_URI as rmw_cyclonedds_cpp does
//   (rmw_node.cpp, check_create_domain);
// - participant: USER_DATA "enclave=<enclave>;" (rmw_node.cpp, rmw_context_impl_s::init);
// - topics: "rt" + the full ROS name (namespace_prefix.hpp), type `<pkg>::msg::dds_::<Type>_`;
// - QoS: every policy rmw sets, set explicitly (rmw_node.cpp, create_readwrite_qos;
//   ros2/rmw rmw/qos_profiles.h for the profiles);
// - graph: `ros_discovery_info`, rmw_dds_common/msg/ParticipantEntitiesInfo, reliable,
//   transient local, keep last 1, without the "rt" prefix; its Gid is 24 bytes in Humble and
//   16 in Jazzy (ros2/rmw_dds_common msg/Gid.msg), so the distro is a setting.
#pragma once

#include <dds/dds.h>

#include <cstdint>
#include <string>
#include <vector>

#include "ros_names.h"

namespace proprio::ros2 {

enum class Distro : std::uint8_t { kHumble, kJazzy };
/// "humble"; "jazzy" (also "iron", "kilted", "rolling": the same Gid).
/// @throws proprio::Error otherwise
Distro parseDistro(const std::string& s);
const char* toString(Distro d);

/// Discovery settings from the environment, read as rcl reads them for `distro`.
struct Discovery {
  std::uint32_t domain_id = 0;
  enum class Range : std::uint8_t { kSubnet, kLocalhost, kOff, kSystemDefault };
  Range range = Range::kSubnet;
  bool localhost_only = false;  ///< Humble's ROS_LOCALHOST_ONLY=1
  std::vector<std::string> static_peers;
  std::string cyclonedds_uri;
  Distro distro = Distro::kHumble;

  /// @throws proprio::Error naming the variable and its value when one is not valid
  static Discovery fromEnvironment(Distro distro);
  /// The Cyclone configuration rmw_cyclonedds_cpp passes to dds_create_domain.
  std::string cycloneConfig() const;
};

/// The QoS policies of a ROS 2 profile that reach DDS.
struct QosProfile {
  bool reliable = true;
  int depth = 10;  ///< keep last this many
  bool transient_local = false;
};
/// rmw_qos_profile_default: reliable, keep last 10, volatile.
inline constexpr QosProfile kQosDefault{true, 10, false};
/// rmw_qos_profile_sensor_data: best effort, keep last 5, volatile.
inline constexpr QosProfile kQosSensorData{false, 5, false};
/// How ROS 2 publishes robot_description (robot_state_publisher): reliable, transient local,
/// keep last 1.
inline constexpr QosProfile kQosLatched{true, 1, true};

/// A new dds_qos_t (free with dds_delete_qos) with every policy rmw_cyclonedds_cpp sets:
/// history, reliability (reliable: max blocking infinite), durability (and the durability
/// service for transient local), deadline and lifespan infinite, liveliness automatic with an
/// infinite lease, and no autodispose of unregistered instances.
dds_qos_t* makeQos(const QosProfile& profile);

/// A participant that is one ROS 2 node.
class DdsNode {
 public:
  /// @throws proprio::Error if the domain or participant cannot be created
  DdsNode(NameResolver names, const Discovery& discovery, const std::string& enclave = "/");
  ~DdsNode();
  DdsNode(const DdsNode&) = delete;
  DdsNode& operator=(const DdsNode&) = delete;

  /// A writer on the ROS topic `ros_name` (resolved: expanded and remapped).
  /// @throws proprio::Error naming the topic if it cannot be made
  dds_entity_t writer(const dds_topic_descriptor_t* type, const std::string& ros_name,
                      const QosProfile& qos);
  /// A reader on the ROS topic `ros_name`.
  dds_entity_t reader(const dds_topic_descriptor_t* type, const std::string& ros_name,
                      const QosProfile& qos);
  /// The full ROS name the last writer() or reader() call resolved.
  const std::string& lastTopic() const { return last_topic_; }
  /// Publishes the node's entry in ros_discovery_info (its readers and writers so far).
  void announce();

  dds_entity_t participant() const { return participant_; }
  const NameResolver& names() const { return names_; }
  Distro distro() const { return distro_; }

 private:
  dds_entity_t topic(const dds_topic_descriptor_t* type, const std::string& ros_name);
  NameResolver names_;
  Distro distro_;
  dds_entity_t domain_ = 0, participant_ = 0, discovery_writer_ = 0;
  std::vector<dds_guid_t> readers_, writers_;
  std::string last_topic_;
};

}  // namespace proprio::ros2
