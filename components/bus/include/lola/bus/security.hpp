// DDS Security for a participant (deploy/security/README.md): authentication (builtin.PKI-DH),
// access control (builtin.Access-Permissions) and encryption or signing (builtin.AES-GCM-GMAC),
// from the files deploy/security/make-certs writes.
//
// A node is secure when LOLA_SECURITY_DIR names such a directory; LOLA_SECURITY_IDENTITY says
// which of its identities (sub-directories) the node is (default: the node's name).
// `deploy/compose run|up --secure` sets both for every component.
#pragma once

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <string>

namespace lola::bus {

/// The six files of one secure participant. Empty identity_ca: not secure.
struct SecurityFiles {
  std::string identity_ca;           // the CA that signed every participant's certificate
  std::string identity_certificate;  // this participant's certificate
  std::string private_key;           // its private key (unencrypted PEM)
  std::string permissions_ca;        // the CA that signed governance and permissions
  std::string governance;            // the signed domain governance (governance.p7s)
  std::string permissions;           // this participant's signed permissions (permissions.p7s)

  bool enabled() const { return !identity_ca.empty(); }
};

/// The files of `identity` in a make-certs directory `dir`: dir/ca.cert.pem (both CAs),
/// dir/governance.p7s, dir/IDENTITY/{cert.pem,key.pem,permissions.p7s}.
SecurityFiles security_files_in(const std::string& dir, const std::string& identity);

/// From LOLA_SECURITY_DIR and LOLA_SECURITY_IDENTITY (default `default_identity`); not
/// enabled when LOLA_SECURITY_DIR is unset or empty. Throws BusError when
/// LOLA_SECURITY_IDENTITY is set without LOLA_SECURITY_DIR (a half-configured secure node).
SecurityFiles security_from_environment(const std::string& default_identity);

/// Throws BusError naming the first file that is missing or unreadable.
void check_security_files(const SecurityFiles& files);

/// Checks the files (check_security_files), then sets the dds.sec.* properties of the
/// three builtin plugins on `qos`, with file:// URIs of absolute paths (Fast DDS takes no other form).
void apply_security(const SecurityFiles& files, eprosima::fastdds::dds::DomainParticipantQos& qos);

}  // namespace lola::bus
