// One reading of a --token-file for the server, the worker and the client: a file written
// with CRLF line ends or a trailing blank must give all three the same token, or every
// call fails as "wrong bearer token". One reading of the TLS PEM files for all three.

#include "proto/credentials.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

namespace crosscut {
namespace {

std::string WriteTokenFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(BearerToken, LineEndsAndSurroundingBlanksAreNotPartOfTheToken) {
  const std::string token = "0123456789abcdef0123";
  for (const std::string& text : {token, token + "\n", token + "\r\n", "  " + token + " \t\r\n",
                                  token + "\nsecond line is ignored\n"}) {
    absl::StatusOr<std::string> read = ReadBearerTokenFile(WriteTokenFile("token", text));
    ASSERT_TRUE(read.ok()) << read.status();
    EXPECT_EQ(*read, token);
  }
  EXPECT_EQ(BearerMetadataValue(token), "Bearer " + token);
}

TEST(BearerToken, ShortBlankOrMissingTokensAreRefusedNamingTheFile) {
  const std::string short_path = WriteTokenFile("short", "abc\n");
  absl::StatusOr<std::string> short_token = ReadBearerTokenFile(short_path);
  ASSERT_FALSE(short_token.ok());
  EXPECT_EQ(short_token.status().message(),
            "--token-file=" + short_path + ": the token is 3 characters; it must be at least 16");
  absl::StatusOr<std::string> inner_blank =
      ReadBearerTokenFile(WriteTokenFile("blank", "01234567 89abcdef01\n"));
  ASSERT_FALSE(inner_blank.ok());
  EXPECT_NE(inner_blank.status().message().find("must not hold whitespace"), std::string::npos);
  absl::StatusOr<std::string> empty = ReadBearerTokenFile(WriteTokenFile("empty", "\n"));
  EXPECT_FALSE(empty.ok());
  absl::StatusOr<std::string> missing = ReadBearerTokenFile("/nonexistent/token", "--tok");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().message(), "--tok=/nonexistent/token: cannot read the file");
}

TEST(PemFile, IsReadWholeAndAFileWithoutAPemBlockIsRefusedNamingTheOption) {
  const std::string pem =
      "-----BEGIN CERTIFICATE-----\r\nMIIB\r\n-----END CERTIFICATE-----\r\n";
  absl::StatusOr<std::string> read = ReadPemFile(WriteTokenFile("ca.pem", pem), "--tls-ca");
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(*read, pem);
  const std::string token_path = WriteTokenFile("not.pem", "0123456789abcdef0123\n");
  absl::StatusOr<std::string> not_pem = ReadPemFile(token_path, "--tls-cert");
  ASSERT_FALSE(not_pem.ok());
  EXPECT_EQ(not_pem.status().message(),
            "--tls-cert=" + token_path + ": not a PEM file (no \"-----BEGIN \" line)");
  absl::StatusOr<std::string> missing = ReadPemFile("/nonexistent/key.pem", "--tls-key");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().message(), "--tls-key=/nonexistent/key.pem: cannot read the file");
}

}  // namespace
}  // namespace crosscut
