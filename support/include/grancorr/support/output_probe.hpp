#pragma once
// Whether a file can be written, found out before any work by doing it: access(W_OK) says yes to
// root everywhere, even on /proc. A file that exists is opened for writing without changing it;
// for one that does not, a file beside it is created and removed again. Header-only: both
// programs may use it.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace grancorr::support {

// "" when `path` can be written, else why not (strerror, e.g. "Permission denied"; "is a directory").
inline std::string cannot_write(const std::string& path) {
  if (path.empty()) return "empty file name";
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) return "is a directory";
    const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);  // no O_TRUNC: the old file stays intact
    if (fd < 0) return std::strerror(errno);
    ::close(fd);
    return "";
  }
  // A name of this process's own: processes probing the same output at once (MPI ranks) do not meet.
  const std::string probe = path + ".probe-" + std::to_string(::getpid());
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) return errno == EEXIST ? "" : std::strerror(errno);
  ::close(fd);
  if (::unlink(probe.c_str()) != 0) return std::strerror(errno);
  return "";
}

}  // namespace grancorr::support
