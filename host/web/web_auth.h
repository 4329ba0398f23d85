// Who may use the operator's page (host/web/web_server.h):
//   * Localhost only by default. The page's token (32 hex digits) is kept in the sessions folder
//     (<sessions>/web.token, mode 0600), made and printed once at cibd's first start.
//   * Bound to loopback: GET requests need no token, but their Host header must name this host
//     (localhost, 127.0.0.1, [::1]): a page of another site whose name points to 127.0.0.1 (DNS
//     rebinding) is refused. The page itself carries the token for its POSTs.
//   * Bound to another address (the LAN): every request needs the token, in the X-CIB-Token header
//     or, for what a browser fetches without headers (the page, the live stream, images,
//     downloads), a `token` query parameter.
//   * State-changing requests are POSTs with the token in the X-CIB-Token header, always: a
//     cross-site request cannot set that header, so no other site can move the motor.
#ifndef CIB_WEB_WEB_AUTH_H
#define CIB_WEB_WEB_AUTH_H

#include <string>

namespace cib::web {

// Reads path, or makes it (0600, random) when it does not exist; *made tells which. Throws
// std::runtime_error naming the file when it cannot be read, made, or is readable by others.
std::string LoadOrCreateToken(const std::string& path, bool* made);
// Constant-time comparison of a given token with the right one (false for an empty one).
bool TokenMatches(const std::string& given, const std::string& token);
// True if host:port of a Host header names the loopback interface.
bool LoopbackHost(const std::string& host_header);
// True if the listen address is a loopback one ("127.0.0.1", "localhost", "::1").
bool LoopbackAddress(const std::string& address);

}  // namespace cib::web

#endif
