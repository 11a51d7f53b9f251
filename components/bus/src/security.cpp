#include "lola/bus/security.hpp"

#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <utility>

#include "lola/bus/participant.hpp"

namespace lola::bus {

namespace {
// Fast DDS resolves a relative file: URI against the process's working directory, which is
// not where the files were named; make every path absolute while we still know it.
std::string absolute(const std::string& path) {
  if (path.empty() || path.front() == '/') return path;
  char cwd[PATH_MAX];
  if (!getcwd(cwd, sizeof cwd)) return path;
  return std::string(cwd) + "/" + path;
}
}  // namespace

SecurityFiles security_files_in(const std::string& dir, const std::string& identity) {
  const std::string root = absolute(dir);
  const std::string own = root + "/" + identity;
  SecurityFiles files;
  files.identity_ca = root + "/ca.cert.pem";
  files.permissions_ca = root + "/ca.cert.pem";
  files.governance = root + "/governance.p7s";
  files.identity_certificate = own + "/cert.pem";
  files.private_key = own + "/key.pem";
  files.permissions = own + "/permissions.p7s";
  return files;
}

SecurityFiles security_from_environment(const std::string& default_identity) {
  const char* dir = std::getenv("LOLA_SECURITY_DIR");
  const char* identity = std::getenv("LOLA_SECURITY_IDENTITY");
  if (!dir || !*dir) {
    if (identity && *identity)
      throw BusError(std::string("LOLA_SECURITY_IDENTITY=") + identity +
                     " is set but LOLA_SECURITY_DIR is not: no security material to use");
    return {};
  }
  return security_files_in(dir, identity && *identity ? identity : default_identity);
}

void check_security_files(const SecurityFiles& files) {
  const std::pair<const char*, const std::string*> named[] = {
      {"identity CA", &files.identity_ca},
      {"identity certificate", &files.identity_certificate},
      {"private key", &files.private_key},
      {"permissions CA", &files.permissions_ca},
      {"governance", &files.governance},
      {"permissions", &files.permissions}};
  for (const auto& [what, path] : named) {
    if (path->empty()) throw BusError(std::string("DDS Security: no ") + what + " file given");
    std::ifstream stream(*path);
    if (!stream)
      throw BusError(*path + ": cannot read the DDS Security " + what + " (" +
                     std::strerror(errno) + "; deploy/security/make-certs writes it)");
  }
}

void apply_security(const SecurityFiles& files,
                    eprosima::fastdds::dds::DomainParticipantQos& qos) {
  check_security_files(files);
  auto& properties = qos.properties().properties();
  auto set = [&properties](const std::string& name, const std::string& value) {
    properties.emplace_back(name, value);
  };
  const std::string auth = "dds.sec.auth.builtin.PKI-DH.";
  const std::string access = "dds.sec.access.builtin.Access-Permissions.";
  set("dds.sec.auth.plugin", "builtin.PKI-DH");
  set(auth + "identity_ca", "file://" + absolute(files.identity_ca));
  set(auth + "identity_certificate", "file://" + absolute(files.identity_certificate));
  set(auth + "private_key", "file://" + absolute(files.private_key));
  set("dds.sec.access.plugin", "builtin.Access-Permissions");
  set(access + "permissions_ca", "file://" + absolute(files.permissions_ca));
  set(access + "governance", "file://" + absolute(files.governance));
  set(access + "permissions", "file://" + absolute(files.permissions));
  set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

}  // namespace lola::bus
