// The two socket helpers the link and the simulated drone share.
#pragma once

#include <netinet/in.h>

#include <optional>
#include <string>

namespace skygraph::ardrone {

// host:port as an IPv4 address; nullopt when host is not a dotted IPv4 address.
std::optional<sockaddr_in> ipv4(const std::string& host, int port);
// Data (or a connection) waiting on fd within timeout_ms.
bool readable(int fd, int timeout_ms);

}  // namespace skygraph::ardrone
