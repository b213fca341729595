#pragma once
// The files that secure the sweep service, read one way by the server, the worker and the
// client. The bearer token: a --token-file written on any system (a trailing newline, CRLF
// line ends, a trailing blank) gives all three the same token. TLS: PEM certificates and
// keys are passed to gRPC whole.

#include <string>

#include "absl/status/statusor.h"

namespace crosscut {

// gRPC metadata key of the token; its value is "Bearer " + token.
inline constexpr char kAuthorizationMetadataKey[] = "authorization";
inline constexpr size_t kMinimumTokenLength = 16;

// The token held by the file at `path`: its first line without surrounding whitespace.
// Refused, naming `option` and the path, if the file cannot be read or the token is
// shorter than kMinimumTokenLength or holds whitespace.
absl::StatusOr<std::string> ReadBearerTokenFile(const std::string& path,
                                                const std::string& option = "--token-file");

std::string BearerMetadataValue(const std::string& token);

// The whole text of a PEM file (--tls-cert, --tls-key, --tls-ca); refused, naming `option`
// and the path, if it cannot be read or holds no PEM block.
absl::StatusOr<std::string> ReadPemFile(const std::string& path, const std::string& option);

}  // namespace crosscut
