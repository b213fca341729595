#pragma once
// The bearer token that guards the sweep service: one reading of a --token-file for the
// server, the worker and the client, so that a file written on any system (a trailing
// newline, CRLF line ends, a trailing blank) gives all three the same token.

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

}  // namespace crosscut
