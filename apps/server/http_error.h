#pragma once
// An error with the HTTP status it should produce and, for request faults, the JSON pointer of the
// faulty value. Handlers throw it; the server turns it into {"error": ..., "path": ...}.
#include <cloudcurves/core/error.h>

#include <string>

namespace cloudcurves::server {

class HttpError : public Error {
 public:
  HttpError(int status, const std::string& message, std::string pointer = {})
      : Error(message), status_(status), pointer_(std::move(pointer)) {}
  int status() const { return status_; }
  const std::string& pointer() const { return pointer_; }

 private:
  int status_;
  std::string pointer_;
};

}  // namespace cloudcurves::server
