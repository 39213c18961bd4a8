// pendant::dds::security_properties: which files a secure participant presents and how each vendor
// is told (the property names of the DDS Security specification and the vendors' builtin plugins),
// and the refusals at start: a missing file, another vendor than the folder's.
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>

#include "pendant/dds/dds.hpp"
#include "pendant/dds/security.hpp"

namespace {

namespace fs = std::filesystem;
using pendant::dds::Properties;
using pendant::dds::SecurityOptions;
using pendant::dds::Vendor;

/// A folder laid out as `pendant-security init` makes it (contents are not read here).
class SecurityFolder : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("pendant_security_properties_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    for (const char* f : {"ca/ca.pem", "governance.p7s", "identities/esc_output/cert.pem",
                          "identities/esc_output/key.pem", "identities/esc_output/permissions.p7s",
                          "identities/operator/cert.pem", "identities/operator/key.pem",
                          "identities/operator/permissions.p7s"}) {
      fs::create_directories((dir_ / f).parent_path());
      std::ofstream(dir_ / f) << "x\n";
    }
    std::ofstream(dir_ / "dds_vendor") << "cyclonedds\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  SecurityOptions options(std::string identity = "") const {
    SecurityOptions o;
    o.dir = dir_;
    o.identity = std::move(identity);
    return o;
  }
  static std::map<std::string, std::string> as_map(const Properties& p) {
    return {p.begin(), p.end()};
  }
  static std::string error_of(const SecurityOptions& o, const char* name, Vendor v) {
    try {
      (void)pendant::dds::security_properties(o, name, v);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(SecurityFolder, OffWithoutAFolder) {
  EXPECT_TRUE(pendant::dds::security_properties({}, "esc_output", Vendor::kCycloneDds).empty());
  EXPECT_TRUE(pendant::dds::security_properties({}, "esc_output", Vendor::kFastDds).empty());
}

TEST_F(SecurityFolder, CycloneGetsItsPluginsAndFileUris) {
  const auto p =
      as_map(pendant::dds::security_properties(options(), "esc_output", Vendor::kCycloneDds));
  const std::string id = (dir_ / "identities" / "esc_output").string();
  EXPECT_EQ(p.at("dds.sec.auth.library.path"), "dds_security_auth");
  EXPECT_EQ(p.at("dds.sec.auth.library.init"), "init_authentication");
  EXPECT_EQ(p.at("dds.sec.access.library.path"), "dds_security_ac");
  EXPECT_EQ(p.at("dds.sec.crypto.library.path"), "dds_security_crypto");
  EXPECT_EQ(p.at("dds.sec.auth.identity_ca"), "file:" + (dir_ / "ca" / "ca.pem").string());
  EXPECT_EQ(p.at("dds.sec.auth.identity_certificate"), "file:" + id + "/cert.pem");
  EXPECT_EQ(p.at("dds.sec.auth.private_key"), "file:" + id + "/key.pem");
  EXPECT_EQ(p.at("dds.sec.access.permissions_ca"), "file:" + (dir_ / "ca" / "ca.pem").string());
  EXPECT_EQ(p.at("dds.sec.access.governance"), "file:" + (dir_ / "governance.p7s").string());
  EXPECT_EQ(p.at("dds.sec.access.permissions"), "file:" + id + "/permissions.p7s");
}

TEST_F(SecurityFolder, FastDdsGetsBuiltinPluginsAndAbsoluteFileUris) {
  std::ofstream(dir_ / "dds_vendor") << "fastdds\n";
  const auto p = as_map(
      pendant::dds::security_properties(options("operator"), "pendantctl", Vendor::kFastDds));
  const std::string id = (dir_ / "identities" / "operator").string();
  EXPECT_EQ(p.at("dds.sec.auth.plugin"), "builtin.PKI-DH");
  EXPECT_EQ(p.at("dds.sec.access.plugin"), "builtin.Access-Permissions");
  EXPECT_EQ(p.at("dds.sec.crypto.plugin"), "builtin.AES-GCM-GMAC");
  EXPECT_EQ(p.at("dds.sec.auth.builtin.PKI-DH.identity_certificate"), "file://" + id + "/cert.pem");
  EXPECT_EQ(p.at("dds.sec.auth.builtin.PKI-DH.private_key"), "file://" + id + "/key.pem");
  EXPECT_EQ(p.at("dds.sec.access.builtin.Access-Permissions.permissions"),
            "file://" + id + "/permissions.p7s");
  EXPECT_EQ(p.at("dds.sec.auth.builtin.PKI-DH.identity_ca").rfind("file:///", 0), 0U);
}

TEST_F(SecurityFolder, IdentityDefaultsToTheParticipantName) {
  const auto p =
      as_map(pendant::dds::security_properties(options(), "operator", Vendor::kCycloneDds));
  EXPECT_NE(p.at("dds.sec.auth.identity_certificate").find("/identities/operator/"),
            std::string::npos);
}

TEST_F(SecurityFolder, MissingIdentityNamesTheFileAndHowToAddIt) {
  const std::string e = error_of(options(), "estimator", Vendor::kCycloneDds);
  EXPECT_NE(e.find("identities/estimator/cert.pem: missing"), std::string::npos) << e;
  EXPECT_NE(e.find("security add estimator --role"), std::string::npos) << e;
}

TEST_F(SecurityFolder, MissingGovernanceNamesTheFile) {
  fs::remove(dir_ / "governance.p7s");
  const std::string e = error_of(options(), "esc_output", Vendor::kFastDds);
  EXPECT_NE(e.find("governance.p7s: missing"), std::string::npos) << e;
}

TEST_F(SecurityFolder, TheOtherVendorIsRefusedWithTheReason) {
  // The folder secures a Cyclone DDS system: a Fast DDS participant would fail every handshake.
  const std::string e = error_of(options(), "esc_output", Vendor::kFastDds);
  EXPECT_NE(e.find("secures a cyclonedds system"), std::string::npos) << e;
  EXPECT_NE(e.find("this participant is fastdds"), std::string::npos) << e;
  EXPECT_NE(e.find("handshakes between Cyclone DDS 0.10 and Fast DDS 2.9 fail"), std::string::npos)
      << e;
  // And a participant refuses to be created at all (before anything is sent).
  pendant::dds::ParticipantOptions po;
  po.vendor = Vendor::kFastDds;
  po.name = "esc_output";
  po.security = options();
  EXPECT_THROW(pendant::dds::Participant{po}, std::runtime_error);
}

TEST_F(SecurityFolder, CommandLineAndEnvironment) {
  ::setenv("PENDANT_SECURITY_DIR", dir_.c_str(), 1);
  ::setenv("PENDANT_SECURITY_IDENTITY", "operator", 1);
  const auto env = SecurityOptions::from_env();
  EXPECT_EQ(env.dir, dir_);
  EXPECT_EQ(env.identity, "operator");
  CLI::App app;
  pendant::dds::ParticipantOptions po;
  pendant::dds::add_cli_options(app, po);
  const char* argv[] = {"x", "--security-identity", "esc_output"};
  app.parse(3, argv);
  EXPECT_EQ(po.security.dir, dir_);               // from the environment
  EXPECT_EQ(po.security.identity, "esc_output");  // the flag wins
  ::unsetenv("PENDANT_SECURITY_DIR");
  ::unsetenv("PENDANT_SECURITY_IDENTITY");
  EXPECT_FALSE(SecurityOptions::from_env().enabled());
}

}  // namespace
