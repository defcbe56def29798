#include "dds_node.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "dds_util.h"
#include "proprio/core/error.h"
#include "proprio_ros2_jazzy_types.h"
#include "proprio_ros2_types.h"

namespace proprio::ros2 {

Distro parseDistro(const std::string& s) {
  if (s == "humble") return Distro::kHumble;
  // Iron changed rmw_dds_common's Gid to 16 bytes (ros2/rmw_dds_common#68); Jazzy and later
  // keep it.
  if (s == "jazzy" || s == "iron" || s == "kilted" || s == "rolling") return Distro::kJazzy;
  throw Error("ROS 2 distribution '" + s + "' is not humble, iron, jazzy, kilted or rolling");
}

const char* toString(Distro d) { return d == Distro::kHumble ? "humble" : "jazzy"; }

namespace {

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v == nullptr ? "" : v;
}

}  // namespace

Discovery Discovery::fromEnvironment(Distro distro) {
  Discovery d;
  d.distro = distro;
  // rcl_get_default_domain_id: strtoul with base 0; empty is the default.
  const std::string id = env("ROS_DOMAIN_ID");
  if (!id.empty()) {
    char* end = nullptr;
    errno = 0;
    const unsigned long v = std::strtoul(id.c_str(), &end, 0);  // NOLINT(google-runtime-int)
    if (*end != '\0' || id[0] == '-')
      throw Error("ROS_DOMAIN_ID '" + id + "' is not an integral number");
    // Cyclone maps domain d to UDP ports 7400 + 250 d + ...: above 232 they pass 65535.
    if (errno == ERANGE || v > 232) throw Error("ROS_DOMAIN_ID " + id + " is out of range (0-232)");
    d.domain_id = static_cast<std::uint32_t>(v);
  }
  const std::string localhost = env("ROS_LOCALHOST_ONLY");
  if (!localhost.empty() && localhost != "0" && localhost != "1")
    throw Error("ROS_LOCALHOST_ONLY '" + localhost + "' is not 0 or 1");
  const std::string range = env("ROS_AUTOMATIC_DISCOVERY_RANGE");
  if (distro == Distro::kHumble) {
    d.localhost_only = localhost == "1";
  } else {
    if (range.empty())
      d.range = localhost == "1" ? Range::kLocalhost : Range::kSubnet;  // rcl: deprecated alias
    else if (range == "SUBNET")
      d.range = Range::kSubnet;
    else if (range == "LOCALHOST")
      d.range = Range::kLocalhost;
    else if (range == "OFF")
      d.range = Range::kOff;
    else if (range == "SYSTEM_DEFAULT")
      d.range = Range::kSystemDefault;
    else
      throw Error("ROS_AUTOMATIC_DISCOVERY_RANGE '" + range +
                  "' is not SUBNET, LOCALHOST, OFF or SYSTEM_DEFAULT");
    const std::string peers = env("ROS_STATIC_PEERS");
    size_t k = 0;
    while (k < peers.size()) {
      const size_t e = std::min(peers.find(';', k), peers.size());
      if (e > k) d.static_peers.push_back(peers.substr(k, e - k));
      k = e + 1;
    }
  }
  d.cyclonedds_uri = env("CYCLONEDDS_URI");
  return d;
}

std::string Discovery::cycloneConfig() const {
  std::string config;
  if (distro == Distro::kHumble) {
    if (localhost_only)
      config =
          "<CycloneDDS><Domain><General><Interfaces><NetworkInterface address=\"127.0.0.1\"/>"
          "</Interfaces></General></Domain></CycloneDDS>,";
    return config + cyclonedds_uri;
  }
  const bool localhost_peer = range == Range::kLocalhost;
  const bool add_peers = range == Range::kSubnet || range == Range::kLocalhost;
  const bool no_multicast = range == Range::kLocalhost || range == Range::kOff;
  if (localhost_peer || add_peers || no_multicast) {
    config = "<CycloneDDS><Domain>";
    if (no_multicast) config += "<General><AllowMulticast>false</AllowMulticast></General>";
    if (range == Range::kOff) {
      config += "<Discovery><ParticipantIndex>none</ParticipantIndex>";
      config += "<Tag>ros_discovery_off_" + std::to_string(::getpid()) + "</Tag>";
    } else {
      config += "<Discovery><ParticipantIndex>auto</ParticipantIndex>";
      config += "<MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>";
    }
    if ((add_peers && !static_peers.empty()) || localhost_peer) {
      config += "<Peers>";
      if (localhost_peer) config += "<Peer address=\"localhost\"/>";
      for (const std::string& p : static_peers) config += "<Peer address=\"" + p + "\"/>";
      config += "</Peers>";
    }
    config += "</Discovery></Domain></CycloneDDS>,";
  }
  return config + cyclonedds_uri;
}

dds_qos_t* makeQos(const QosProfile& p) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_writer_data_lifecycle(q, false);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, p.depth);
  if (p.reliable)
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_INFINITY);
  else
    dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  if (p.transient_local) {
    dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_durability_service(q, DDS_SECS(0), DDS_HISTORY_KEEP_LAST, p.depth,
                                DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  } else {
    dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  }
  dds_qset_deadline(q, DDS_INFINITY);
  dds_qset_lifespan(q, DDS_INFINITY);
  dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, DDS_INFINITY);
  return q;
}

namespace {

using QosPtr = std::unique_ptr<dds_qos_t, decltype(&dds_delete_qos)>;

void check(dds_return_t r, const std::string& what) {
  if (r < 0) throw Error(what + ": " + dds_strretcode(r));
}

// The Jazzy ParticipantEntitiesInfo under its ROS type name (its IDL lives in another module,
// beside Humble's of the same name).
const dds_topic_descriptor_t kJazzyInfo = {
    proprio_jazzy_rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc.m_size,
    proprio_jazzy_rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc.m_align,
    // Without the XTypes type information idlc wrote (it names the prefixed module): matched by
    // the type name, as rmw_cyclonedds' own types (which carry none) are.
    proprio_jazzy_rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc.m_flagset &
        ~static_cast<uint32_t>(DDS_TOPIC_XTYPES_METADATA),
    proprio_jazzy_rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc.m_nkeys,
    "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_",
    proprio_jazzy_rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc.m_keys,
    proprio_jazzy_rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc.m_nops,
    proprio_jazzy_rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc.m_ops,
    proprio_jazzy_rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc.m_meta,
    {nullptr, 0},
    {nullptr, 0},
    proprio_jazzy_rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc
        .restrict_data_representation};

// One ParticipantEntitiesInfo of either distro: the Gid types differ in their size only.
template <typename Info, typename NodeInfo, typename Gid>
dds_return_t writeInfo(dds_entity_t writer, const dds_guid_t& participant, const std::string& ns,
                       const std::string& node, const std::vector<dds_guid_t>& readers,
                       const std::vector<dds_guid_t>& writers) {
  auto gid = [](const dds_guid_t& g) {
    Gid out{};
    std::memcpy(out.data, g.v, std::min(sizeof(out.data), sizeof(g.v)));
    return out;
  };
  std::vector<Gid> rd, wr;
  for (const auto& g : readers) rd.push_back(gid(g));
  for (const auto& g : writers) wr.push_back(gid(g));
  NodeInfo ni{};  // string<=256: fixed arrays of 257 (the names are checked to fit)
  std::snprintf(ni.node_namespace, sizeof ni.node_namespace, "%s", ns.c_str());
  std::snprintf(ni.node_name, sizeof ni.node_name, "%s", node.c_str());
  view(ni.reader_gid_seq, rd.data(), rd.size());
  view(ni.writer_gid_seq, wr.data(), wr.size());
  Info info{};
  info.gid = gid(participant);
  view(info.node_entities_info_seq, &ni, 1);
  return dds_write(writer, &info);
}

}  // namespace

DdsNode::DdsNode(NameResolver names, const Discovery& discovery, const std::string& enclave)
    : names_(std::move(names)), distro_(discovery.distro) {
  const std::string config = discovery.cycloneConfig();
  domain_ = dds_create_domain(discovery.domain_id, config.c_str());
  // A domain this process made already (a second node in it) is used as it is.
  if (domain_ < 0 && domain_ != DDS_RETCODE_PRECONDITION_NOT_MET)
    throw Error("cannot create DDS domain " + std::to_string(discovery.domain_id) + " (" +
                dds_strretcode(domain_) + "); Cyclone configuration: " + config);
  QosPtr pq(dds_create_qos(), &dds_delete_qos);
  const std::string user_data = "enclave=" + (enclave.empty() ? "/" : enclave) + ";";
  dds_qset_userdata(pq.get(), user_data.data(), user_data.size());
  participant_ = dds_create_participant(discovery.domain_id, pq.get(), nullptr);
  if (participant_ < 0)
    throw Error(std::string("cannot create the DDS participant: ") + dds_strretcode(participant_));
  // ros_discovery_info: keep last 1, reliable, transient local (rmw_context_impl_s::init).
  const dds_topic_descriptor_t* info_type =
      distro_ == Distro::kHumble ? &rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc
                                 : &kJazzyInfo;
  const dds_entity_t t =
      dds_create_topic(participant_, info_type, "ros_discovery_info", nullptr, nullptr);
  check(t, "cannot create topic ros_discovery_info");
  QosPtr q(makeQos(kQosLatched), &dds_delete_qos);
  discovery_writer_ = dds_create_writer(participant_, t, q.get(), nullptr);
  check(discovery_writer_, "cannot create the ros_discovery_info writer");
}

DdsNode::~DdsNode() {
  if (participant_ > 0) dds_delete(participant_);
}

dds_entity_t DdsNode::topic(const dds_topic_descriptor_t* type, const std::string& ros_name) {
  last_topic_ = names_.resolve(ros_name);
  const std::string dds_name = ddsTopicName(last_topic_);
  const dds_entity_t t = dds_create_topic(participant_, type, dds_name.c_str(), nullptr, nullptr);
  check(t, "cannot create DDS topic " + dds_name + " of type " + type->m_typename);
  return t;
}

dds_entity_t DdsNode::writer(const dds_topic_descriptor_t* type, const std::string& ros_name,
                             const QosProfile& qos) {
  const dds_entity_t t = topic(type, ros_name);
  QosPtr q(makeQos(qos), &dds_delete_qos);
  const dds_entity_t w = dds_create_writer(participant_, t, q.get(), nullptr);
  check(w, "cannot create a writer on " + last_topic_);
  dds_guid_t g;
  check(dds_get_guid(w, &g), "dds_get_guid");
  writers_.push_back(g);
  return w;
}

dds_entity_t DdsNode::reader(const dds_topic_descriptor_t* type, const std::string& ros_name,
                             const QosProfile& qos) {
  const dds_entity_t t = topic(type, ros_name);
  QosPtr q(makeQos(qos), &dds_delete_qos);
  const dds_entity_t r = dds_create_reader(participant_, t, q.get(), nullptr);
  check(r, "cannot create a reader on " + last_topic_);
  dds_guid_t g;
  check(dds_get_guid(r, &g), "dds_get_guid");
  readers_.push_back(g);
  return r;
}

void DdsNode::announce() {
  dds_guid_t pg;
  check(dds_get_guid(participant_, &pg), "dds_get_guid");
  const dds_return_t r =
      distro_ == Distro::kHumble
          ? writeInfo<rmw_dds_common_msg_dds__ParticipantEntitiesInfo_,
                      rmw_dds_common_msg_dds__NodeEntitiesInfo_, rmw_dds_common_msg_dds__Gid_>(
                discovery_writer_, pg, names_.ns(), names_.node(), readers_, writers_)
          : writeInfo<proprio_jazzy_rmw_dds_common_msg_dds__ParticipantEntitiesInfo_,
                      proprio_jazzy_rmw_dds_common_msg_dds__NodeEntitiesInfo_,
                      proprio_jazzy_rmw_dds_common_msg_dds__Gid_>(
                discovery_writer_, pg, names_.ns(), names_.node(), readers_, writers_);
  check(r, "cannot publish ros_discovery_info");
}

}  // namespace proprio::ros2
