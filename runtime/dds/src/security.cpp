// DDS Security settings of a pendant::dds participant (see pendant/dds/security.hpp).
#include "pendant/dds/security.hpp"

#include <unistd.h>
#include <CLI/CLI.hpp>

#include <cstdlib>
#include <fstream>
#include <stdexcept>

#include "pendant/dds/dds.hpp"

namespace pendant::dds {

SecurityOptions SecurityOptions::from_env() {
  SecurityOptions o;
  if (const char* d = std::getenv("PENDANT_SECURITY_DIR"); d && *d) o.dir = d;
  if (const char* i = std::getenv("PENDANT_SECURITY_IDENTITY"); i && *i) o.identity = i;
  return o;
}

void add_security_cli_options(CLI::App& app, SecurityOptions& options) {
  app.add_option("--security-dir", options.dir,
                 "DDS Security folder (deploy/pendant security init); empty: security off")
      ->envname("PENDANT_SECURITY_DIR");
  app.add_option("--security-identity", options.identity,
                 "identity in the security folder (default: the participant's name)")
      ->envname("PENDANT_SECURITY_IDENTITY")
      ->capture_default_str();
}

namespace {

std::filesystem::path require_file(const std::filesystem::path& p, const std::string& how) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p, ec)) {
    throw std::runtime_error("DDS Security: " + p.string() + ": missing; " + how);
  }
  if (::access(p.c_str(), R_OK) != 0) {
    throw std::runtime_error("DDS Security: " + p.string() +
                             ": not readable by this user (run as the user that owns the "
                             "identity, or give it read access)");
  }
  return p;
}

std::string read_word(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::string w;
  in >> w;
  return w;
}

}  // namespace

Properties security_properties(const SecurityOptions& options, std::string_view participant_name,
                               Vendor vendor) {
  if (!options.enabled()) return {};
  std::error_code ec;
  const auto dir = std::filesystem::absolute(options.dir, ec);
  const std::string identity =
      options.identity.empty() ? std::string(participant_name) : options.identity;
  const std::string init = "make it with `deploy/pendant security init " + dir.string() + "`";
  const auto ca = require_file(dir / "ca" / "ca.pem", init);
  const auto governance = require_file(dir / "governance.p7s", init);
  const auto id_dir = dir / "identities" / identity;
  const std::string add = "no identity '" + identity + "' (PENDANT_SECURITY_IDENTITY / " +
                          "--security-identity, default the participant's name); add it with " +
                          "`deploy/pendant security add " + identity + " --role ROLE " +
                          dir.string() + "`";
  const auto cert = require_file(id_dir / "cert.pem", add);
  const auto key = require_file(id_dir / "key.pem", add);
  const auto permissions = require_file(id_dir / "permissions.p7s", add);

  // One vendor per secured system: Fast DDS 2.9 opens the handshake with DH+MODP-2048, whose
  // public key Cyclone DDS 0.10 does not parse, and which side opens depends on the participants'
  // GUIDs (deploy/security/README.md, "Mixed vendors"). Refused here, before anything is sent.
  const auto vendor_file = dir / "dds_vendor";
  if (std::filesystem::exists(vendor_file, ec)) {
    const std::string wanted = read_word(vendor_file);
    if (!wanted.empty() && wanted != to_string(vendor)) {
      throw std::runtime_error(
          "DDS Security: " + dir.string() + " secures a " + wanted + " system (" +
          vendor_file.string() + "), but this participant is " + std::string(to_string(vendor)) +
          ": secure handshakes between Cyclone DDS 0.10 and Fast DDS 2.9 fail (Fast DDS starts "
          "with DH+MODP-2048, whose key Cyclone cannot parse), so a secured system runs one "
          "vendor; run this process with PENDANT_DDS=" +
          wanted);
    }
  }

  if (vendor == Vendor::kCycloneDds) {
    const auto uri = [](const std::filesystem::path& p) { return "file:" + p.string(); };
    return {
        {"dds.sec.auth.library.path", "dds_security_auth"},
        {"dds.sec.auth.library.init", "init_authentication"},
        {"dds.sec.auth.library.finalize", "finalize_authentication"},
        {"dds.sec.crypto.library.path", "dds_security_crypto"},
        {"dds.sec.crypto.library.init", "init_crypto"},
        {"dds.sec.crypto.library.finalize", "finalize_crypto"},
        {"dds.sec.access.library.path", "dds_security_ac"},
        {"dds.sec.access.library.init", "init_access_control"},
        {"dds.sec.access.library.finalize", "finalize_access_control"},
        {"dds.sec.auth.identity_ca", uri(ca)},
        {"dds.sec.auth.identity_certificate", uri(cert)},
        {"dds.sec.auth.private_key", uri(key)},
        {"dds.sec.access.permissions_ca", uri(ca)},
        {"dds.sec.access.governance", uri(governance)},
        {"dds.sec.access.permissions", uri(permissions)},
    };
  }
  // Fast DDS wants file:///absolute URIs.
  const auto uri = [](const std::filesystem::path& p) { return "file://" + p.string(); };
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", uri(ca)},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(cert)},
      {"dds.sec.auth.builtin.PKI-DH.private_key", uri(key)},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(ca)},
      {"dds.sec.access.builtin.Access-Permissions.governance", uri(governance)},
      {"dds.sec.access.builtin.Access-Permissions.permissions", uri(permissions)},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

}  // namespace pendant::dds
