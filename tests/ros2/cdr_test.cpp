// Every message type proprio_ros2 publishes or subscribes to, against an independent ROS 2 CDR
// implementation (@foxglove/rosmsg2-serialization, pinned in tests/ros2/js/package-lock.json):
// foxglove writes a message with a distinct value in every field; proprio's generated types
// (msg_to_idl.py + idlc) decode it and encode it again with Cyclone's XCDR1 serializer, the one
// the node's writers use; the bytes must be foxglove's, and foxglove must read them back to the
// same values. Both ROS 2 discovery layouts (Humble's 24-byte Gid, Jazzy's 16) are checked with
// their own definitions.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "proprio_ros2_jazzy_types.h"
#include "proprio_ros2_types.h"
#include "tools.h"

namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<unsigned char>;

const std::string kSource = PROPRIO_SOURCE_DIR;
const std::string kRoots =
    kSource + "/apps/ros2/interfaces proprio_msgs=" + kSource + "/apps/ros/msg";
const std::string kJazzyRoots = kSource + "/apps/ros2/interfaces/jazzy";

using proprio::ros2test::fromHex;
using proprio::ros2test::toHex;

// Runs check.mjs; returns its exit code, its output in `out`.
int node(const std::string& args, std::string& out) {
  return proprio::ros2test::runNode("check.mjs", args, out);
}

// XCDR1 little endian: the encapsulation header rmw_cyclonedds and Cyclone write.
const Bytes kHeader = {0x00, 0x01, 0x00, 0x00};

// Decodes `wire` (header + payload) as `type` and encodes it again; "" or what went wrong.
std::string roundTrip(const dds_topic_descriptor_t& type, const Bytes& wire, Bytes& again) {
  if (wire.size() < 4 || !std::equal(kHeader.begin(), kHeader.end(), wire.begin()))
    return "not XCDR1 little endian: header " +
           toHex(Bytes(wire.begin(), wire.begin() + std::min<size_t>(4, wire.size())));
  Bytes payload(wire.begin() + 4, wire.end());
  if (payload.empty()) return "no payload after the header";
  uint32_t off = 0;
  if (dds_stream_normalize_data(reinterpret_cast<char*>(payload.data()), &off,
                                static_cast<uint32_t>(payload.size()), false, CDR_ENC_VERSION_1,
                                type.m_ops) == nullptr)
    return "Cyclone finds the payload invalid for " + std::string(type.m_typename);
  void* sample = std::calloc(1, type.m_size);
  dds_istream_t is;
  dds_istream_init(&is, static_cast<uint32_t>(payload.size()), payload.data(), CDR_ENC_VERSION_1);
  dds_stream_read(&is, static_cast<char*>(sample), type.m_ops);
  dds_ostream_t os;
  dds_ostream_init(&os, 0, CDR_ENC_VERSION_1);
  dds_stream_write(&os, static_cast<const char*>(sample), type.m_ops);
  again = kHeader;
  again.insert(again.end(), os.m_buffer, os.m_buffer + os.m_index);
  dds_ostream_fini(&os);
  dds_istream_fini(&is);
  dds_stream_free_sample(sample, type.m_ops);
  std::free(sample);
  return "";
}

struct Family {
  std::string roots;
  std::map<std::string, const dds_topic_descriptor_t*> types;
};

TEST(Ros2Cdr, EveryTypeAgreesWithFoxgloveBothWays) {
  const std::vector<Family> families = {
      {kRoots,
       {{"sensor_msgs/JointState", &sensor_msgs_msg_dds__JointState__desc},
        {"std_msgs/String", &std_msgs_msg_dds__String__desc},
        {"proprio_msgs/CollisionState", &proprio_msgs_msg_dds__CollisionState__desc},
        {"proprio_msgs/CollisionEvent", &proprio_msgs_msg_dds__CollisionEvent__desc},
        {"proprio_msgs/ReactionCommand", &proprio_msgs_msg_dds__ReactionCommand__desc},
        {"geometry_msgs/WrenchStamped", &geometry_msgs_msg_dds__WrenchStamped__desc},
        {"geometry_msgs/PointStamped", &geometry_msgs_msg_dds__PointStamped__desc},
        {"visualization_msgs/Marker", &visualization_msgs_msg_dds__Marker__desc},
        {"visualization_msgs/MarkerArray", &visualization_msgs_msg_dds__MarkerArray__desc},
        {"rmw_dds_common/ParticipantEntitiesInfo",
         &rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc},
        {"franka_msgs/FrankaRobotState", &franka_msgs_msg_dds__FrankaRobotState__desc},
        {"lbr_fri_idl/LBRState", &lbr_fri_idl_msg_dds__LBRState__desc}}},
      {kJazzyRoots,
       {{"rmw_dds_common/ParticipantEntitiesInfo",
         &proprio_jazzy_rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc}}}};
  const fs::path dir = fs::temp_directory_path() / ("proprio_cdr_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  int family = 0;
  for (const Family& f : families) {
    std::string names;
    for (const auto& [name, desc] : f.types) names += (names.empty() ? "" : ",") + name;
    const std::string theirs = (dir / ("foxglove_" + std::to_string(family) + ".json")).string();
    const std::string ours = (dir / ("proprio_" + std::to_string(family) + ".json")).string();
    ++family;
    std::string out;
    ASSERT_EQ(node("write " + theirs + " " + names + " " + f.roots, out), 0)
        << out << "\n(tests/ros2/js needs `npm ci`: scripts/install-deps.sh runs it)";
    nlohmann::json cases = nlohmann::json::parse(std::ifstream(theirs));
    ASSERT_EQ(cases.size(), f.types.size());
    for (auto& c : cases) {
      const std::string type = c["type"];
      const Bytes wire = fromHex(c["hex"]);
      Bytes again;
      const std::string problem = roundTrip(*f.types.at(type), wire, again);
      ASSERT_EQ(problem, "") << type;
      // Content, not length: foxglove does not pad; Cyclone pads nothing here either.
      EXPECT_EQ(toHex(again), toHex(wire)) << type;
      c["hex"] = toHex(again);  // foxglove reads proprio's bytes back
    }
    std::ofstream(ours) << cases.dump();
    out.clear();
    EXPECT_EQ(node("read " + ours + " " + f.roots, out), 0) << out;
    EXPECT_NE(out.find(std::to_string(f.types.size()) + " of " + std::to_string(f.types.size()) +
                       " messages agree"),
              std::string::npos)
        << out;
  }
  fs::remove_all(dir);
}

// A corrupted message is refused by the decoder, never read past its end.
TEST(Ros2Cdr, TruncatedOrCorruptedPayloadsAreRefused) {
  std::string out;
  const fs::path file =
      fs::temp_directory_path() / ("proprio_cdr_bad_" + std::to_string(::getpid()) + ".json");
  ASSERT_EQ(node("write " + file.string() + " sensor_msgs/JointState " + kRoots, out), 0) << out;
  const nlohmann::json cases = nlohmann::json::parse(std::ifstream(file));
  fs::remove(file);
  const Bytes wire = fromHex(cases[0]["hex"]);
  Bytes again;
  for (size_t n = 4; n < wire.size(); ++n) {
    const Bytes cut(wire.begin(), wire.begin() + static_cast<long>(n));
    EXPECT_NE(roundTrip(sensor_msgs_msg_dds__JointState__desc, cut, again), "") << n;
  }
  Bytes huge = wire;
  // The name sequence's length (after stamp, and frame_id "s3" padded to 4): far past the end.
  huge[20] = huge[21] = huge[22] = 0xff;
  huge[23] = 0x7f;
  EXPECT_NE(roundTrip(sensor_msgs_msg_dds__JointState__desc, huge, again), "");
  Bytes big_endian = wire;
  big_endian[1] = 0x00;
  EXPECT_NE(roundTrip(sensor_msgs_msg_dds__JointState__desc, big_endian, again), "");
}

}  // namespace
