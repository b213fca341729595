#include "proto/credentials.h"

#include <fstream>
#include <sstream>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"

namespace crosscut {

absl::StatusOr<std::string> ReadBearerTokenFile(const std::string& path,
                                                const std::string& option) {
  std::ifstream in(path);
  if (!in) {
    return absl::NotFoundError(absl::StrFormat("%s=%s: cannot read the file", option, path));
  }
  std::string line;
  std::getline(in, line);
  const char* kBlank = " \t\r\n\f\v";
  const size_t first = line.find_first_not_of(kBlank);
  const std::string token =
      first == std::string::npos ? "" : line.substr(first, line.find_last_not_of(kBlank) - first + 1);
  if (token.find_first_of(kBlank) != std::string::npos) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s=%s: the token must not hold whitespace", option, path));
  }
  if (token.size() < kMinimumTokenLength) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s=%s: the token is %d characters; it must be at least %d", option, path, token.size(),
        kMinimumTokenLength));
  }
  return token;
}

std::string BearerMetadataValue(const std::string& token) { return "Bearer " + token; }

absl::StatusOr<std::string> ReadPemFile(const std::string& path, const std::string& option) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return absl::NotFoundError(absl::StrFormat("%s=%s: cannot read the file", option, path));
  }
  std::stringstream text;
  text << in.rdbuf();
  // gRPC reports a file without a PEM block only as a failed handshake, far from its cause.
  if (text.str().find("-----BEGIN ") == std::string::npos) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s=%s: not a PEM file (no \"-----BEGIN \" line)", option, path));
  }
  return text.str();
}

}  // namespace crosscut
