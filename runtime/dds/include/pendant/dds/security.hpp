// DDS Security for pendant::dds participants: which files a participant presents (its identity,
// the authority, governance and permissions) and the vendor properties that turn the three builtin
// plugins on (authentication PKI-DH, access control Permissions, cryptography AES-GCM-GMAC).
//
// The folder is the one `deploy/pendant security init DIR` writes (deploy/security/README.md):
//   DIR/ca/ca.pem  DIR/governance.p7s  DIR/dds_vendor  DIR/identities/NAME/{cert,key}.pem
//   DIR/identities/NAME/permissions.p7s
// Secure mode is on when a folder is given: $PENDANT_SECURITY_DIR or --security-dir. The identity
// is $PENDANT_SECURITY_IDENTITY / --security-identity, else the participant's name (a service's
// name; pendantctl's default is `operator`).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace CLI {
class App;
}

namespace pendant::dds {

enum class Vendor;  // dds.hpp

struct SecurityOptions {
  std::filesystem::path dir;  ///< the security folder; empty: security off
  std::string identity;       ///< identities/<identity>; empty: the participant's name
  bool enabled() const noexcept { return !dir.empty(); }

  /// From PENDANT_SECURITY_DIR and PENDANT_SECURITY_IDENTITY (unset or empty: off / default).
  static SecurityOptions from_env();
};

/// Adds `--security-dir DIR` and `--security-identity NAME` (defaults from the environment
/// variables above, else `options`' values).
void add_security_cli_options(CLI::App& app, SecurityOptions& options);

using Properties = std::vector<std::pair<std::string, std::string>>;

/// The participant QoS properties (dds.sec.auth.*, dds.sec.access.*, dds.sec.crypto.*) that make a
/// participant of `vendor` named `participant_name` secure; empty when security is off. Cyclone
/// DDS gets `file:/abs` URIs and its plugin libraries by name, Fast DDS `file:///abs` URIs and its
/// builtin plugin names.
/// @throws std::runtime_error naming the missing or unreadable file (and how to make it), or when
/// the folder is set up for the other vendor: secure handshakes between Cyclone DDS 0.10 and Fast
/// DDS 2.9 fail (deploy/security/README.md), so a secured system runs one vendor.
Properties security_properties(const SecurityOptions& options, std::string_view participant_name,
                               Vendor vendor);

}  // namespace pendant::dds
