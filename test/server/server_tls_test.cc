// TLS and mutual TLS over real gRPC on 127.0.0.1:0, with certificates made for each test by
// make_test_certs.sh (openssl): a client that trusts the test CA connects, others do not; with a
// client CA configured, only clients holding a certificate from it get through.
#include <gtest/gtest.h>

#include <cstdlib>

#include "atlas/client/atlas_client.h"
#include "atlas/server/access_policy.h"
#include "server_fixture.h"

namespace atlas::server::testing {
namespace {

class ServerTlsTest : public ServerTest {
 protected:
  void SetUp() override {
    ServerTest::SetUp();
    const std::string command = std::string(ATLAS_MAKE_TEST_CERTS) + " '" + dir_ + "'";
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
    config_.tls.cert_file = dir_ + "/server.crt";
    config_.tls.key_file = dir_ + "/server.key";
  }

  std::string Pem(const std::string& name) { return ReadFileBytes(dir_ + "/" + name); }

  // GetStatus through a client that trusts `ca` ("" = plain, no TLS) and shows `cert`, if set.
  absl::Status StatusCall(const std::string& ca, const std::string& cert = "",
                          const std::string& token = "") {
    client::AtlasClientParams params;
    params.target = server_->address();
    params.rpc_timeout_seconds = 20;
    params.tls = !ca.empty();
    if (!ca.empty()) params.tls_ca_pem = Pem(ca + ".crt");
    if (!cert.empty()) {
      params.tls_cert_pem = Pem(cert + ".crt");
      params.tls_key_pem = Pem(cert + ".key");
    }
    params.token = token;
    return client::AtlasClient(params).GetStatus().status();
  }
};

TEST_F(ServerTlsTest, ClientsThatTrustTheCaConnectOthersDoNot) {
  StartServer();
  ASSERT_NE(server_, nullptr);
  EXPECT_TRUE(StatusCall("ca").ok()) << StatusCall("ca");
  EXPECT_EQ(StatusCall("other_ca").code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(StatusCall("").code(), absl::StatusCode::kUnavailable) << "plain text reached TLS";
}

TEST_F(ServerTlsTest, ClientCertificatesAreRequiredWhenAClientCaIsSet) {
  config_.tls.client_ca_file = dir_ + "/ca.crt";
  StartServer();
  ASSERT_NE(server_, nullptr);
  EXPECT_TRUE(StatusCall("ca", "client").ok()) << StatusCall("ca", "client");
  EXPECT_EQ(StatusCall("ca").code(), absl::StatusCode::kUnavailable) << "no client certificate";
  // A self-signed certificate that does not chain to the client CA.
  EXPECT_EQ(StatusCall("ca", "other_ca").code(), absl::StatusCode::kUnavailable);
}

TEST_F(ServerTlsTest, TokensAreStillCheckedOverTls) {
  config_.auth = true;
  config_.tokens = {{"admin", Role::kAdmin, "", Sha256Hex("tls-admin-token")}};
  StartServer();
  ASSERT_NE(server_, nullptr);
  EXPECT_EQ(StatusCall("ca").code(), absl::StatusCode::kUnauthenticated);
  EXPECT_TRUE(StatusCall("ca", "", "tls-admin-token").ok());
}

TEST_F(ServerTlsTest, UnreadableOrMismatchedFilesStopStartUp) {
  config_.tls.key_file = dir_ + "/missing.key";
  auto missing = AtlasServer::Start(config_, nullptr);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find("tls.key_file"), std::string_view::npos)
      << missing.status();

  config_.tls.key_file = dir_ + "/client.key";  // a key that is not the certificate's
  auto mismatched = AtlasServer::Start(config_, nullptr);
  ASSERT_FALSE(mismatched.ok());
  EXPECT_EQ(mismatched.status().code(), absl::StatusCode::kUnavailable) << mismatched.status();
}

}  // namespace
}  // namespace atlas::server::testing
