#pragma once
// Authorisation and status translation for the server's handlers (sweep_server.cpp,
// loop_service.cpp): every handler is its body passed to Guarded.
#include <grpcpp/grpcpp.h>

#include <string>

#include "absl/status/status.h"
#include "common/constant_time.h"
#include "proto/credentials.h"

namespace crosscut {

inline grpc::Status ToGrpc(const absl::Status& s) {
  if (s.ok()) return grpc::Status::OK;
  grpc::StatusCode code = grpc::StatusCode::INTERNAL;
  switch (s.code()) {
    case absl::StatusCode::kInvalidArgument:
      code = grpc::StatusCode::INVALID_ARGUMENT;
      break;
    case absl::StatusCode::kNotFound:
      code = grpc::StatusCode::NOT_FOUND;
      break;
    case absl::StatusCode::kAlreadyExists:
      code = grpc::StatusCode::ALREADY_EXISTS;
      break;
    case absl::StatusCode::kFailedPrecondition:
      code = grpc::StatusCode::FAILED_PRECONDITION;
      break;
    case absl::StatusCode::kResourceExhausted:
      code = grpc::StatusCode::RESOURCE_EXHAUSTED;
      break;
    case absl::StatusCode::kUnavailable:
      code = grpc::StatusCode::UNAVAILABLE;
      break;
    default:
      break;
  }
  return grpc::Status(code, std::string(s.message()));
}

inline grpc::Status Authorize(const grpc::ServerContext* context, const std::string& token) {
  if (token.empty()) return grpc::Status::OK;
  const auto& metadata = context->client_metadata();
  const auto it = metadata.find(kAuthorizationMetadataKey);
  if (it == metadata.end()) {
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                        "authorization: this server needs a bearer token (--token-file)");
  }
  const std::string value(it->second.data(), it->second.size());
  const std::string expected = BearerMetadataValue(token);
  if (!SameSecret(value, expected)) {
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED, "authorization: wrong bearer token");
  }
  return grpc::Status::OK;
}

// Authorisation in one place: every handler of every service (Sweeps, Workers, Loop) is
// its body passed to Guarded, which runs it only for a caller with the token. Not a gRPC
// interceptor: in 1.51 a server interceptor can read the metadata but cannot refuse the
// call before the handler runs (Hijack is client-side only; TryCancel still runs the handler and says
// CANCELLED, not UNAUTHENTICATED with our message), and an AuthMetadataProcessor needs
// secure credentials, which loopback servers (tests, `crosscut run`) do not use. A
// handler that forgets Guarded fails SweepServerTest's test that walks every method of
// every service of crosscut.proto without a token. The health service stays open, by design.
template <class Body>
grpc::Status Guarded(const grpc::ServerContext* context, const std::string& token, Body&& body) {
  if (grpc::Status a = Authorize(context, token); !a.ok()) return a;
  return body();
}

}  // namespace crosscut
