// Issue 7 "Two hosts": the device side (lola_sim, the scenario player) in one Linux network
// namespace, the controllers (hal, planner, observer, mpc_stabilizer, local_stabilizer_ik,
// record) in another, joined by a veth pair (10.203.0.1/30 - 10.203.0.2/30), every
// participant on UDP only: `deploy/compose run --two-hosts` (deploy/launcher/netns.py).
// Without the rights to create namespaces the tests fail and say why: the issue counts a skip
// as a failure (the CI machine runs them as root). tests/fault/two_hosts/README.md.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "lola/test/files.hpp"
#include "lola/test/json.hpp"
#include "lola/test/process.hpp"
#include "lola/test/wait.hpp"

namespace {

using namespace std::chrono_literals;
using lola::test::Json;

const std::string kCompose = std::string(LOLA_SOURCE_DIR) + "/deploy/compose";
const std::map<std::string, std::string> kComposeEnv{{"LOLA_COMPOSE_NO_BUILD", "1"},
                                                     {"LOLA_BIN_DIR", LOLA_BIN_DIR}};
const char* const kDeviceIf = "veth-dev";
// The least that must cross the veth per tick when the data really goes over it: one
// DeviceState (24 joints x q, q_dot, torque, status; IMU; two wrenches: ~0.9 kB) device ->
// controllers, one JointCommand (24 x q_d, q_dot_d: 384 B) back. Discovery alone is a few kB/s.
constexpr long long kMinDeviceToControllersPerTick = 900;
constexpr long long kMinControllersToDevicePerTick = 384;

std::string prefix_for(const std::string& what) {
  return "lola-th-" + what + "-" + std::to_string(getpid());
}

lola::test::RunResult compose(const std::vector<std::string>& args,
                              lola::test::Milliseconds timeout) {
  std::vector<std::string> argv{kCompose};
  argv.insert(argv.end(), args.begin(), args.end());
  return lola::test::run({argv, kComposeEnv}, timeout);
}

std::string why_not_root(const lola::test::RunResult& r) {
  return "could not set up the network namespaces of the test (" +
         (r.status ? r.status->describe() : std::string("timeout")) + "):\n" + r.out + r.err +
         "\nThis test needs the rights to create network namespaces and a veth pair (root, or "
         "CAP_SYS_ADMIN and CAP_NET_ADMIN). It fails instead of skipping: issue 7 counts a skip "
         "as a failure. Run it as root (the CI machine does).";
}

/// A pair of namespaces made with `compose netns up` and removed (`compose netns down`) when
/// the test ends, whatever happens.
class NamespacePair {
 public:
  explicit NamespacePair(std::string prefix) : prefix_(std::move(prefix)) {}
  ~NamespacePair() { compose({"netns", "down", "--netns-prefix", prefix_}, 30s); }
  NamespacePair(const NamespacePair&) = delete;
  NamespacePair& operator=(const NamespacePair&) = delete;

  lola::test::RunResult up() const {
    return compose({"netns", "up", "--netns-prefix", prefix_}, 30s);
  }
  const std::string& prefix() const { return prefix_; }
  std::string device() const { return prefix_ + "-dev"; }
  std::string controllers() const { return prefix_ + "-ctl"; }

 private:
  std::string prefix_;
};

bool namespace_exists(const std::string& name) {
  struct stat st {};
  return stat(("/run/netns/" + name).c_str(), &st) == 0;
}

struct Counters {
  long long rx_bytes = -1, tx_bytes = -1;
};

/// rx/tx bytes of the device's veth end, from the kernel (`ip -j -s link show`).
Counters device_veth(const NamespacePair& pair) {
  const auto r = lola::test::run(
      {{"ip", "-n", pair.device(), "-j", "-s", "link", "show", kDeviceIf}, {}}, 10s);
  Counters c;
  if (!r.status || !r.status->success()) {
    ADD_FAILURE() << "ip -n " << pair.device() << " link show " << kDeviceIf << ": " << r.out
                  << r.err;
    return c;
  }
  const Json j = Json::parse(r.out);
  c.rx_bytes = j[std::size_t{0}]["stats64"]["rx"]["bytes"].as_int();
  c.tx_bytes = j[std::size_t{0}]["stats64"]["tx"]["bytes"].as_int();
  return c;
}

std::string link_target(const std::string& path) {
  char buffer[256];
  const ssize_t n = readlink(path.c_str(), buffer, sizeof buffer - 1);
  return n > 0 ? std::string(buffer, static_cast<std::size_t>(n)) : std::string();
}

/// The network namespace a process is in, as `net:[inode]`; of a named namespace, the same form.
std::string netns_of_pid(int pid) {
  return link_target("/proc/" + std::to_string(pid) + "/ns/net");
}
std::string netns_of_name(const std::string& name) {
  struct stat st {};
  if (stat(("/run/netns/" + name).c_str(), &st) != 0) return "(no namespace " + name + ")";
  return "net:[" + std::to_string(st.st_ino) + "]";
}

/// The /dev/shm files a process has open or mapped (a Fast DDS SHM transport has its port and
/// segment files there); empty for a UDP-only participant.
std::vector<std::string> shm_files_of(int pid) {
  std::vector<std::string> out;
  const std::string proc = "/proc/" + std::to_string(pid);
  std::ifstream maps(proc + "/maps");
  for (std::string line; std::getline(maps, line);) {
    const auto at = line.find("/dev/shm/");
    if (at != std::string::npos) out.push_back(line.substr(at));
  }
  for (const std::string& fd : lola::test::list_dir(proc + "/fd")) {
    const std::string target = link_target(proc + "/fd/" + fd);
    if (target.rfind("/dev/shm/", 0) == 0) out.push_back(target);
  }
  return out;
}

/// The state.json of the only run in `runs_dir`, once every component of it is ready.
std::optional<Json> ready_state(const std::string& runs_dir) {
  std::optional<Json> state;
  lola::test::wait_until(
      [&] {
        for (const std::string& run : lola::test::list_dir(runs_dir, "20")) {
          const auto text = lola::test::read_file(runs_dir + "/" + run + "/state.json");
          if (!text) continue;
          Json j = Json::parse(*text);
          bool all_ready = j["state"].as_string() == "running";
          for (const auto& [name, c] : j["components"].as_object())
            all_ready &= c["state"].as_string() == "ready";
          if (all_ready) {
            state = std::move(j);
            return true;
          }
        }
        return false;
      },
      120s, 100ms);
  return state;
}

Json metrics_in(const std::string& dir) {
  const auto text = lola::test::read_file(dir + "/metrics.json");
  return text ? Json::parse(*text) : Json();
}

void print_latency(const char* what, const Json& m) {
  const Json& l = m["timing"]["loop_latency_us"];
  std::printf(
      "[ figures  ] %s: loop latency device/state k -> device/command k+1 p50 %.0f us, p99 %.0f "
      "us, "
      "max %.0f us (%lld samples); %lld ticks, %lld missed; fell %s\n",
      what, l["p50"].as_number(), l["p99"].as_number(), l["max"].as_number(), l["samples"].as_int(),
      m["ticks"].as_int(), m.contains("missed_ticks") ? m["missed_ticks"].as_int() : 0LL,
      m["fell"].as_bool() ? "yes" : "no");
}

// push_in_place (80 N forward, 60 N left, mpc) in lockstep across the two namespaces: it
// passes as on one host, every component runs in its namespace without shared memory, and the
// device's data crossed the veth.
TEST(TwoHosts, PushInPlaceInLockstepAcrossTwoNamespaces) {
  NamespacePair pair(prefix_for("lock"));
  const auto up = pair.up();
  ASSERT_TRUE(up.status && up.status->success()) << why_not_root(up);
  ASSERT_TRUE(namespace_exists(pair.device()) && namespace_exists(pair.controllers()))
      << up.out << up.err;
  const Counters before = device_veth(pair);

  lola::test::TempDir out("two_hosts");
  const std::string dir = out.path() + "/lockstep", runs = out.path() + "/runs";
  lola::test::Process compose_run(
      {{kCompose, "run", "--domain", "93", "--scenario", "push_in_place", "--two-hosts",
        "--netns-prefix", pair.prefix(), "--no-plots", "--out", dir, "--runs-dir", runs},
       kComposeEnv});
  const auto state = ready_state(runs);
  ASSERT_TRUE(state) << "the graph did not come up within 120 s\n" << compose_run.transcript();
  // Where each process runs, and that none has a shared-memory file (SHM transport off).
  const std::string device_ns = netns_of_name(pair.device()),
                    controllers_ns = netns_of_name(pair.controllers());
  int checked = 0;
  for (const auto& [name, c] : (*state)["components"].as_object()) {
    const int pid = static_cast<int>(c["pid"].as_int());
    const bool device_side = name == "sim" || name == "scenario";
    EXPECT_EQ(netns_of_pid(pid), device_side ? device_ns : controllers_ns)
        << name << " (pid " << pid << ") is not in "
        << (device_side ? pair.device() : pair.controllers());
    const auto shm = shm_files_of(pid);
    EXPECT_TRUE(shm.empty()) << name << " (pid " << pid << ") uses shared memory: " << shm.front();
    ++checked;
  }
  EXPECT_EQ(checked, 8);

  const auto status = compose_run.wait(300s);
  ASSERT_TRUE(status) << "compose run did not end within 300 s\n" << compose_run.transcript();
  EXPECT_TRUE(status->success()) << status->describe() << "\n" << compose_run.transcript();
  const Counters after = device_veth(pair);

  const Json m = metrics_in(dir);
  ASSERT_TRUE(m.type() == Json::Type::object) << "no metrics.json\n" << compose_run.transcript();
  // What the single-host run gives (tests/integration/mpc, Fig. 4): no fall, all ticks, no
  // sample lost, inclination bounded.
  EXPECT_FALSE(m["fell"].as_bool());
  EXPECT_EQ(m["ticks"].as_int(), 14000);
  EXPECT_EQ(m["samples_missed"].as_int(), 0);
  EXPECT_LT(m["max_abs_inclination_deg"]["x"].as_number(), 12.0);
  EXPECT_LT(m["max_abs_inclination_deg"]["y"].as_number(), 12.0);

  const long long sent = after.tx_bytes - before.tx_bytes,
                  received = after.rx_bytes - before.rx_bytes;
  const long long ticks = m["ticks"].as_int();
  EXPECT_GE(sent, ticks * kMinDeviceToControllersPerTick) << "device -> controllers over the veth";
  EXPECT_GE(received, ticks * kMinControllersToDevicePerTick)
      << "controllers -> device over the veth";
  // compose's own account (two_hosts.json) agrees with the kernel's.
  const auto report = lola::test::read_file(dir + "/two_hosts.json");
  ASSERT_TRUE(report) << compose_run.transcript();
  const Json th = Json::parse(*report);
  EXPECT_EQ(th["transport"].as_string(), "udp");
  EXPECT_EQ(th["placement"]["sim"].as_string(), pair.device());
  EXPECT_EQ(th["placement"]["hal"].as_string(), pair.controllers());
  EXPECT_LE(th["veth_during_run"]["device"]["tx_bytes"].as_int(), sent);
  EXPECT_GE(th["veth_during_run"]["device"]["tx_bytes"].as_int(),
            ticks * kMinDeviceToControllersPerTick);

  std::printf(
      "[ figures  ] lockstep across two namespaces: max |inclination| x %.2f y %.2f deg; veth %.1f "
      "MB "
      "device -> controllers, %.1f MB back (%.0f / %.0f B per tick)\n",
      m["max_abs_inclination_deg"]["x"].as_number(), m["max_abs_inclination_deg"]["y"].as_number(),
      static_cast<double>(sent) / 1e6, static_cast<double>(received) / 1e6,
      static_cast<double>(sent) / static_cast<double>(ticks),
      static_cast<double>(received) / static_cast<double>(ticks));
  print_latency("push_in_place, lockstep, two namespaces", m);
  if (HasFailure()) out.keep();
}

// The same in realtime (1 kHz wall time; sim, hal and lsik at SCHED_FIFO 20), to measure the
// loop latency across the veth. The namespaces are compose's own this time: created for the
// run and removed after. Only generous sanity bounds: the machine is shared and noisy, and a
// realtime push_in_place on a loaded 2-core machine can fall on one host too (README Numbers),
// so the fall is reported, not asserted.
TEST(TwoHosts, RealtimeLoopLatencyAcrossTwoNamespaces) {
  NamespacePair pair(prefix_for("rt"));  // removes them if compose could not
  ASSERT_FALSE(namespace_exists(pair.device()));
  lola::test::TempDir out("two_hosts_rt");
  const std::string dir = out.path() + "/realtime";
  const auto r = compose({"run", "--domain", "94", "--scenario", "push_in_place", "--realtime",
                          "--two-hosts", "--netns-prefix", pair.prefix(), "--no-plots", "--out",
                          dir, "--runs-dir", out.path() + "/runs"},
                         240s);
  ASSERT_TRUE(r.status) << "compose run did not end within 240 s\n" << r.out << r.err;
  ASSERT_EQ(r.out.find("cannot create network namespaces"), std::string::npos) << why_not_root(r);
  EXPECT_NE(r.out.find("[netns] removed " + pair.device() + ", " + pair.controllers()),
            std::string::npos)
      << r.out << r.err;
  EXPECT_FALSE(namespace_exists(pair.device()) || namespace_exists(pair.controllers()))
      << "compose left the namespaces behind";

  const Json m = metrics_in(dir);
  ASSERT_TRUE(m.type() == Json::Type::object) << "no metrics.json\n" << r.out << r.err;
  print_latency("push_in_place, realtime, two namespaces", m);
  const Json& latency = m["timing"]["loop_latency_us"];
  // Sanity only: on a loaded machine the robot can fall within seconds and the player can
  // lose most of its truth samples (samples_missed), so the device time the run covered is
  // taken from duration_s, not from the player's tick count.
  const double device_s = m["duration_s"].as_number();
  EXPECT_GE(device_s, 3.0) << "the loop ran less than 3 s of device time";
  EXPECT_GE(latency["samples"].as_int(), 100) << "fewer than 100 loop latency samples";
  EXPECT_LT(latency["p50"].as_number(), 20000.0) << "p50 loop latency above 20 ms";
  if (!m["fell"].as_bool()) {
    EXPECT_TRUE(r.status->success()) << r.out << r.err;
  }
  const auto report = lola::test::read_file(dir + "/two_hosts.json");
  ASSERT_TRUE(report) << r.out << r.err;
  const Json th = Json::parse(*report);
  // device/state goes to the hal and to the recorder across the veth, the commands come back.
  const auto device_ticks = static_cast<long long>(device_s * 1000.0);
  EXPECT_GE(th["veth_during_run"]["device"]["tx_bytes"].as_int(),
            device_ticks * kMinDeviceToControllersPerTick);
  EXPECT_GE(th["veth_during_run"]["device"]["rx_bytes"].as_int(),
            device_ticks * kMinControllersToDevicePerTick);
  if (HasFailure()) out.keep();
}

// Without the rights (here: compose run as `nobody`), `compose netns up` says so and fails,
// and leaves nothing behind.
TEST(TwoHosts, WithoutTheRightsComposeSaysSoAndFails) {
  const std::string prefix = prefix_for("nobody");
  std::vector<std::string> argv{kCompose, "netns", "up", "--netns-prefix", prefix};
  if (geteuid() == 0)
    argv.insert(argv.begin(),
                {"setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", "--inh-caps=-all"});
  const auto r = lola::test::run({argv, kComposeEnv}, 30s);
  NamespacePair cleanup(prefix);
  ASSERT_TRUE(r.status) << r.out << r.err;
  EXPECT_FALSE(r.status->success()) << r.out << r.err;
  EXPECT_NE(r.err.find("cannot create network namespaces"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("need root"), std::string::npos) << r.err;
  EXPECT_FALSE(namespace_exists(prefix + "-dev") || namespace_exists(prefix + "-ctl"));
}

}  // namespace
